#pragma once
// Two spheres on the x axis of a large periodic box, approaching head-on: the textbook collision.
#include <cmath>
#include <numbers>

#include "sim/engine/system.hpp"

namespace mm::sim::test {

struct Pair {
  double a1 = 1.0, a2 = 1.0, density = 2000.0;
  double m1() const { return density * 4.0 / 3.0 * std::numbers::pi * a1 * a1 * a1; }
  double m2() const { return density * 4.0 / 3.0 * std::numbers::pi * a2 * a2 * a2; }
  double reduced_mass() const { return m1() * m2() / (m1() + m2()); }
};

// Particles just apart (gap), relative speed v0 along x.
inline System make_collision(const Pair& pair, const ContactParams& params, double dt, double v0,
                             double gap = 1e-3, double box = 30.0) {
  Particles p;
  p.resize(2, params.frictional());
  p.radius = {pair.a1, pair.a2};
  p.set_solid_spheres(pair.density);
  const double c = 0.5 * box;
  p.x = {c - pair.a1 - 0.5 * gap, c + pair.a2 + 0.5 * gap};
  p.y = {c, c};
  p.z = {c, c};
  // centre of mass at rest
  const double m1 = pair.m1(), m2 = pair.m2();
  p.vx = {v0 * m2 / (m1 + m2), -v0 * m1 / (m1 + m2)};
  p.id = {0, 1};
  return System(std::move(p), box, params, dt, 0.3);
}

inline double distance(const System& s) {
  const auto& p = s.particles();
  double dx = p.x[1] - p.x[0];
  const double L = s.box().length;
  if (dx > 0.5 * L) dx -= L;
  if (dx < -0.5 * L) dx += L;
  return std::hypot(dx, p.y[1] - p.y[0], p.z[1] - p.z[0]);
}

inline double approach_speed(const System& s) {  // > 0 when approaching along x
  const auto& p = s.particles();
  return p.vx[0] - p.vx[1];
}

// Contact duration of the linear visco-elastic pair: t_c = pi / omega.
inline double contact_time(double k, double gamma, double m_r) {
  const double eta = gamma / (2.0 * m_r);
  return std::numbers::pi / std::sqrt(k / m_r - eta * eta);
}

// Runs until the pair has separated (or max_steps); returns the relative speed after.
inline double collide(System& s, long max_steps, bool* separated = nullptr) {
  const double contact = s.particles().radius[0] + s.particles().radius[1];
  bool touched = false;
  for (long i = 0; i < max_steps; ++i) {
    s.step();
    const double d = distance(s);
    if (d < contact) touched = true;
    if (touched && d > contact) {
      if (separated) *separated = true;
      return -approach_speed(s);
    }
  }
  if (separated) *separated = false;
  return -approach_speed(s);
}

}  // namespace mm::sim::test
