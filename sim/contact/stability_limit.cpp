#include "sim/contact/stability_limit.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numbers>

namespace mm::sim {

double mode_time_step_limit(double omega2, double g) {
  const double denominator = g + std::sqrt(g * g + 4.0 * omega2);
  return denominator > 0.0 ? 4.0 / denominator : std::numeric_limits<double>::infinity();
}

TimeStepLimit time_step_limit(const ContactParams& c, double radius_min, double density) {
  const double m = density * 4.0 / 3.0 * std::numbers::pi * radius_min * radius_min * radius_min;
  const double inertia = 0.4 * m * radius_min * radius_min;
  const double m_r = 0.5 * m;
  TimeStepLimit l;
  l.omega2_normal = c.k2hat() / m_r;
  l.g_normal = c.gamma_n / m_r + c.gamma_b() / m;
  l.normal = mode_time_step_limit(l.omega2_normal, l.g_normal);
  l.tangential = std::numeric_limits<double>::infinity();
  if (c.frictional()) {
    const double m_t = m / 7.0;
    l.omega2_tangential = c.kt() / m_t;
    l.g_tangential = c.gamma_t() / m_t + std::max(c.gamma_b() / m, c.gamma_br() / inertia);
    l.tangential = mode_time_step_limit(l.omega2_tangential, l.g_tangential);
  }
  l.dt_max = std::min(l.normal, l.tangential);
  l.governing = l.tangential < l.normal ? "tangential (rotational)" : "normal";
  return l;
}

std::string TimeStepLimit::describe() const {
  std::string s = fmt::format("{} mode of the two smallest particles governs; dt_max = 4/(g + "
                              "sqrt(g^2 + 4 omega^2)): normal {:.6g} (omega^2 = {:.6g}, g = {:.6g})",
                              governing, normal, omega2_normal, g_normal);
  if (std::isfinite(tangential))
    s += fmt::format(", tangential {:.6g} (omega^2 = {:.6g}, g = {:.6g})", tangential,
                     omega2_tangential, g_tangential);
  return s;
}

}  // namespace mm::sim
