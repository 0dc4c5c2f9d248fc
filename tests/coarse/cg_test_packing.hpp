#pragma once
// Test helper for the coarse-graining tests: random polydisperse packings in a periodic box with
// contacts from an exact all-pairs overlap search (minimum image), linear normal forces plus a
// random tangential part (so sigma_c is non-symmetric), random velocities.
#include <cmath>
#include <numbers>
#include <random>

#include "coarse/snapshot.hpp"

namespace mm::coarse::test {

inline Snapshot random_packing(int n, double volume_fraction, unsigned seed, double r_min = 0.5,
                               double r_max = 1.5, bool friction = true) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Snapshot s;
  s.source = "random_packing";
  Particles& p = s.particles;
  double vol = 0.0;
  for (int i = 0; i < n; ++i) {
    const double r = r_min + (r_max - r_min) * u(rng);
    p.id.push_back(100 + i);
    p.radius.push_back(r);
    p.mass.push_back(2.0 * 4.0 / 3.0 * std::numbers::pi * r * r * r);
    vol += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  const double l = std::cbrt(vol / volume_fraction);
  s.box.lo = Vec3(-0.3 * l, 0.1, 2.0);
  s.box.hi = s.box.lo + Vec3(l, l, l);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    p.position.push_back(s.box.lo + l * Vec3(u(rng), u(rng), u(rng)));
    p.velocity.push_back(Vec3(0.3 + g(rng), -0.2 + g(rng), g(rng)));
  }
  Contacts c;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const Vec3 b = s.box.minimum_image(p.position[i] - p.position[j]);
      const double d = b.norm(), overlap = p.radius[i] + p.radius[j] - d;
      if (overlap <= 0.0) continue;
      const Vec3 normal = b / d;
      Vec3 f = 100.0 * overlap * normal;
      if (friction) {
        Vec3 t(g(rng), g(rng), g(rng));
        t -= t.dot(normal) * normal;
        f += 0.3 * f.norm() * t.normalized();
      }
      c.id_i.push_back(p.id[i]);
      c.id_j.push_back(p.id[j]);
      c.force.push_back(f);
      c.branch.push_back(b);
    }
  s.contacts = c;
  return s;
}

// sum_c f (x) l / V, row-major.
inline Eigen::Matrix3d contact_virial(const Snapshot& s) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < s.contacts->size(); ++k) m += s.contacts->force[k] * s.contacts->branch[k].transpose();
  return m / s.box.volume();
}

}  // namespace mm::coarse::test
