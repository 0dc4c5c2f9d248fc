#include "coarse/fields/box_average.hpp"

#include <cmath>
#include <fmt/format.h>
#include <stdexcept>
#include <unordered_map>

namespace mm::coarse {

BoxAverage box_average(const Snapshot& s, const BoxAverageOptions& options) {
  if (s.box.triclinic())
    throw std::invalid_argument(fmt::format("{}: triclinic box (xy {} xz {} yz {}): the box average needs an orthogonal box",
                                            s.source, s.box.xy, s.box.xz, s.box.yz));
  if (!s.contacts) throw std::invalid_argument(fmt::format("{}: no contacts (give the contact file)", s.source));
  const Particles& p = s.particles;
  const double V = s.box.volume();
  if (!(V > 0.0)) throw std::invalid_argument(fmt::format("{}: box volume {} is not positive", s.source, V));
  if (p.has_velocity() && p.mass.size() != p.size())
    throw std::invalid_argument(fmt::format("{}: velocities without masses: the kinetic stress needs them", s.source));

  BoxAverage out;
  std::unordered_map<std::int64_t, std::size_t> index;
  index.reserve(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) index.emplace(p.id[k], k);

  const Contacts& c = *s.contacts;
  const bool given_branch = c.branch.size() == c.size();
  for (std::size_t k = 0; k < c.size(); ++k) {
    Vec3 l;
    if (given_branch) {
      l = c.branch[k];
    } else {
      const auto i = index.find(c.id_i[k]), j = index.find(c.id_j[k]);
      if (i == index.end() || j == index.end())
        throw std::invalid_argument(fmt::format("{}: contact {} names particle {} or {}, not in the snapshot", s.source, k, c.id_i[k], c.id_j[k]));
      l = s.box.minimum_image(p.position[i->second] - p.position[j->second]);
    }
    out.contact_stress += c.force[k] * l.transpose();
  }
  out.contact_stress /= V;
  out.contacts = c.size();

  if (p.has_velocity()) {
    Vec3 u = Vec3::Zero();
    if (options.subtract_mean_velocity) {
      double M = 0.0;
      for (std::size_t k = 0; k < p.size(); ++k) { u += p.mass[k] * p.velocity[k]; M += p.mass[k]; }
      if (M > 0.0) u /= M;
    }
    for (std::size_t k = 0; k < p.size(); ++k) {
      const Vec3 w = p.velocity[k] - u;
      out.kinetic_stress += p.mass[k] * w * w.transpose();
    }
    out.kinetic_stress /= V;
  }
  out.stress = out.contact_stress + out.kinetic_stress;
  double solid = 0.0;
  for (const double a : p.radius) solid += 4.0 / 3.0 * M_PI * a * a * a;
  out.volume_fraction = solid / V;
  out.coordination = p.size() ? 2.0 * static_cast<double>(c.size()) / static_cast<double>(p.size()) : 0.0;
  return out;
}

}  // namespace mm::coarse
