#pragma once
// Stability limit of the time step for the engine's integrator (docs/reliability.md).
//
// The integrator is leapfrog with the dashpots fed the lagging half-step velocity (System::step:
// forces at x(t+dt) with v(t+dt/2)). For one linear mode  q'' = -w2 q - g q'  it is
//   u_{n+1} = (1 - g dt) u_n - w2 dt q_n,   q_{n+1} = q_n + dt u_{n+1},
// whose amplification matrix has trace 2 - w2 dt^2 - g dt and determinant 1 - g dt. Both roots lie
// inside the unit circle iff  w2 dt^2 + 2 g dt < 4, i.e.
//   dt < dt_max(w2, g) = 4 / (g + sqrt(g^2 + 4 w2))     (2/omega undamped, 2/g for a free dashpot).
// The tightest two-body modes are those of the two smallest particles (mass m, m_r = m/2):
//   normal:      w2 = k2hat/m_r (k2hat bounds every un/reloading stiffness k2),
//                g  = gamma_n/m_r + gamma_b/m;
//   tangential:  the spring kt moves the contact point through translation AND rotation,
//                1/m_t = 2/m + 2 a^2/I = 7/m  (I = 2/5 m a^2), so w2 = kt/m_t = 3.5 kt/m_r,
//                g <= gamma_t/m_t + max(gamma_b/m, gamma_br/I)  (a bound: the mode mixes both).
// The adhesive branch -kc*delta has negative stiffness: it gives a physical divergence, not an
// oscillation, and sets no stability bound. Many-body modes (a particle pressed by Z neighbours)
// are stiffer than any pair, so the pair limit is necessary, not sufficient, in dense packings.

#include <string>

#include "sim/contact/contact_params.hpp"

namespace mm::sim {

// dt_max of one damped linear mode of the integrator (infinite when w2 = g = 0).
double mode_time_step_limit(double omega2, double g);

struct TimeStepLimit {
  double dt_max = 0.0;             // the tightest of the modes below
  double normal = 0.0;             // normal mode of the two smallest particles
  double tangential = 0.0;         // tangential/rotational mode (infinite when frictionless)
  double omega2_normal = 0.0, g_normal = 0.0, omega2_tangential = 0.0, g_tangential = 0.0;
  std::string governing;           // "normal" or "tangential (rotational)"
  std::string describe() const;    // the numbers, for error messages
};

// Limit for solid spheres of the given density, the smallest of radius radius_min.
TimeStepLimit time_step_limit(const ContactParams& c, double radius_min, double density);

}  // namespace mm::sim
