#include "sim/contact/force_curve.hpp"

#include "sim/contact/luding_normal.hpp"

namespace mm::sim {

std::vector<double> hysteretic_force_curve(const ContactParams& p, double a1, double a2,
                                           const std::vector<double>& overlaps) {
  const LudingPairLaw law(p, a1 * a2 / (a1 + a2));
  std::vector<double> force;
  force.reserve(overlaps.size());
  double delta_max = 0.0;
  for (double delta : overlaps) {
    if (delta <= 0.0) {
      delta_max = 0.0;
      force.push_back(0.0);
    } else {
      force.push_back(law.force(delta, delta_max));
    }
  }
  return force;
}

}  // namespace mm::sim
