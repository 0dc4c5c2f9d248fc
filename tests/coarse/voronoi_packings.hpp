#pragma once
// Packings for the power-cell tests: random polydisperse spheres (overlaps allowed, as in the
// LAMMPS `create_atoms random` initial state) and lattices with known cells.
#include <cmath>
#include <numbers>
#include <random>

#include "coarse/snapshot.hpp"

namespace mm::coarse::testing {

inline Snapshot cube_snapshot(double length) {
  Snapshot s;
  s.box.lo = Vec3::Zero();
  s.box.hi = Vec3::Constant(length);
  s.source = "test";
  return s;
}

inline void add_particle(Snapshot& s, const Vec3& x, double r) {
  s.particles.id.push_back(static_cast<std::int64_t>(s.particles.size()));
  s.particles.position.push_back(x);
  s.particles.radius.push_back(r);
}

// n spheres with radii uniform in [rmin, rmax], centres uniform in a cube sized so that the sum
// of ball volumes over the box volume is `nu`.
inline Snapshot random_packing(int n, double nu, unsigned seed, double rmin = 0.5, double rmax = 1.5) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> radius(rmin, rmax), unit(0.0, 1.0);
  std::vector<double> r(n);
  double balls = 0.0;
  for (double& ri : r) {
    ri = radius(rng);
    balls += 4.0 / 3.0 * std::numbers::pi * ri * ri * ri;
  }
  const double length = std::cbrt(balls / nu);
  Snapshot s = cube_snapshot(length);
  for (int i = 0; i < n; ++i) add_particle(s, Vec3(unit(rng), unit(rng), unit(rng)) * length, r[i]);
  return s;
}

}  // namespace mm::coarse::testing
