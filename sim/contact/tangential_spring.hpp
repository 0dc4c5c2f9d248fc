#pragma once
// Tangential force: linear spring with history, dashpot, Coulomb limit (Luding 2008, Sect. 2.2).
//
//   xi  <- rotate(xi) + v_t*dt           spring elongation, kept in the current tangent plane
//   f_t  = -kt*xi - gamma_t*v_t          trial force on particle i
//   |f_t| > mu_s*F_n  (stick test)  ->   f_t = mu_d*F_n * f_t/|f_t|, and the spring is reset to
//                                        xi = -(f_t + gamma_t*v_t)/kt  (it carries the sliding force)
//   A sliding contact stays sliding while |f_t| > mu_d*F_n and sticks again below: with
//   mu_s > mu_d a steady drive slides steadily (no artificial stick-slip at every step).
// Objective update: the old elongation is projected onto the new tangent plane and rescaled to
// its old length (as LAMMPS pair granular `linear_history`), so a rigid rotation of the pair
// neither creates nor destroys stored tangential energy.

#include <cmath>

#include "sim/contact/contact_params.hpp"
#include "sim/contact/vec3.hpp"

namespace mm::sim {

struct TangentialLaw {
  double kt = 0, gamma_t = 0, mu_s = 0, mu_d = 0, kc = 0;
  CoulombNormal normal = CoulombNormal::total;

  TangentialLaw() = default;
  explicit TangentialLaw(const ContactParams& p)
      : kt(p.kt()), gamma_t(p.gamma_t()), mu_s(p.mu_s), mu_d(p.mu_d), kc(p.kc()),
        normal(p.coulomb_normal) {}

  // The normal force that bounds friction: f_n is hysteretic + viscous, delta the overlap.
  double coulomb_normal_force(double f_n, double delta) const {
    if (normal == CoulombNormal::total) return std::abs(f_n);
    const double repulsive = f_n + kc * delta;
    return repulsive > 0.0 ? repulsive : 0.0;
  }
};

// Keeps the spring in the plane normal to n without changing its length.
[[gnu::always_inline]] inline void rotate_into_tangent_plane(Vec3& xi, const Vec3& n) {
  const double before2 = xi.squaredNorm();
  if (before2 == 0.0) return;
  xi -= xi.dot(n) * n;
  const double after2 = xi.squaredNorm();
  if (after2 > 0.0) xi *= std::sqrt(before2 / after2);
}

struct TangentialResult {
  Vec3 force;    // on particle i
  bool sliding;  // the Coulomb limit was active this step
  double slip_dissipation = 0.0;  // spring energy lost to the reset on slip: kt/2 (|xi_trial|^2 - |xi|^2)
};

// v_t: tangential relative velocity of i's contact point w.r.t. j's. Updates xi and the contact's
// sliding state in place.
// Always inlined: it runs once per contact per step, and a call spills the force loop's registers.
[[gnu::always_inline]] inline TangentialResult tangential_force(const TangentialLaw& law, Vec3& xi, bool& sliding,
                                         const Vec3& n, const Vec3& v_t, double dt, double f_n,
                                         double delta) {
  rotate_into_tangent_plane(xi, n);
  xi += v_t * dt;
  Vec3 f = -law.kt * xi - law.gamma_t * v_t;
  const double limit_normal = law.coulomb_normal_force(f_n, delta);
  const double f2 = f.squaredNorm();
  const double limit = (sliding ? law.mu_d : law.mu_s) * limit_normal;
  if (f2 > limit * limit) {
    const double fmag = std::sqrt(f2);
    f *= law.mu_d * limit_normal / fmag;
    const double trial2 = xi.squaredNorm();
    xi = -(f + law.gamma_t * v_t) / law.kt;
    sliding = true;
    return {f, true, 0.5 * law.kt * (trial2 - xi.squaredNorm())};
  }
  sliding = false;
  return {f, false, 0.0};
}

}  // namespace mm::sim
