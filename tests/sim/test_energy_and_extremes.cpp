// Energy conservation of the integrator and stability at the extremes of the contact law.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/contact/luding_normal.hpp"
#include "two_particle_setup.hpp"

using namespace mm::sim;
using namespace mm::sim::test;

namespace {
ContactParams elastic_undamped() {
  ContactParams p;
  p.k1_over_k = 1.0;
  p.gamma_n = 0.0;
  p.mu_s = p.mu_d = 0.0;
  p.kt_over_k = 0.0;
  p.gammab_over_gamma = p.gammabr_over_gamma = p.gammat_over_gamma = 0.0;
  return p;
}

// Velocity Verlet conserves, for a linear system, H = K + U - (dt^2/8) sum |F|^2/m exactly.
double shadow_energy(const System& s) {
  const auto& p = s.particles();
  double f2m = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    f2m += (p.fx[i] * p.fx[i] + p.fy[i] * p.fy[i] + p.fz[i] * p.fz[i]) * p.inv_mass[i];
  return s.kinetic_energy() + s.last_sums().elastic_energy - s.dt() * s.dt() / 8.0 * f2m;
}
}  // namespace

TEST(EnergyConservation, UndampedElasticOscillationConservesEnergyOver1e5Steps) {
  // A periodic chain of 4 spheres, each pressed against both neighbours: it oscillates forever
  // without any contact opening, a linear system.
  const ContactParams params = elastic_undamped();
  Particles p;
  p.resize(4, false);
  const double spacing = 1.95, L = 4 * spacing;
  for (int i = 0; i < 4; ++i) {
    p.radius[i] = 1.0;
    p.x[i] = spacing * (i + 0.5);
    p.y[i] = p.z[i] = 0.5 * L;
    p.vx[i] = (i % 2 ? -1.0 : 1.0) * 0.01 + 0.003 * i;  // a mix of modes
    p.id[i] = i;
  }
  p.set_solid_spheres(2000.0);
  const Pair pair{1.0, 1.0};
  const double dt = contact_time(params.k, 0.0, pair.reduced_mass()) / 50.0;
  System s(std::move(p), L, params, dt, 0.3);
  for (int i = 0; i < 3; ++i) s.step(true);
  const double e0 = shadow_energy(s);
  double worst = 0.0;
  for (int i = 0; i < 100000; ++i) {
    s.step(true);
    ASSERT_EQ(s.last_sums().contacts, 4u) << "a contact opened at step " << i;
    worst = std::max(worst, std::abs(shadow_energy(s) - e0) / e0);
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(Extremes, HighCohesionLargeOverlapsNearTheStabilityLimitAndOverdampedStayFinite) {
  struct Case { double kc_over_k, gamma, dt_factor; };
  const Pair pair{0.5, 1.5};
  const double m_r = pair.reduced_mass();
  ContactParams base;
  base.mu_s = base.mu_d = 0.5;
  base.gammab_over_gamma = 0.0;
  // Two-body stability limit of velocity Verlet: dt < 2/omega_0, omega_0 = sqrt(k2hat/m_r).
  const double dt_limit = 2.0 / std::sqrt(base.k / m_r);
  const double gamma_over = 4.0 * std::sqrt(base.k * m_r);  // eta = 2 omega_0: overdamped
  for (const Case c : {Case{20.0, 1000.0, 0.9}, Case{20.0, 1000.0, 0.1},
                       Case{0.0, gamma_over, 0.02}, Case{20.0, gamma_over, 0.1}}) {
    ContactParams params = base;
    params.kc_over_k = c.kc_over_k;
    params.gamma_n = c.gamma;
    const double dt = c.dt_factor * dt_limit;
    // fast enough to press the overlap to 0.3 a12 when undamped: (1/2) k1 d^2 = (1/2) m_r v^2
    const double a12 = pair.a1 * pair.a2 / (pair.a1 + pair.a2);
    const double v0 = 0.3 * a12 * std::sqrt(params.k1() / m_r);
    System s = make_collision(pair, params, dt, v0, 1e-9);
    const LudingPairLaw law(params, a12);
    double max_overlap = 0.0;
    for (int i = 0; i < 20000; ++i) {
      const double d_before = distance(s);
      std::vector<ContactRecord> records;
      s.step(true, &records);
      const auto& p = s.particles();
      for (double v : {p.x[0], p.x[1], p.vx[0], p.vx[1], p.fx[0], p.fx[1], p.wx[0], p.wy[1]})
        ASSERT_TRUE(std::isfinite(v)) << "case kc " << c.kc_over_k << " step " << i;
      if (!records.empty()) {
        const ContactRecord& r = records[0];
        max_overlap = std::max(max_overlap, r.overlap);
        const double f_n = r.force_n[0] * r.branch[0] + r.force_n[1] * r.branch[1] + r.force_n[2] * r.branch[2];
        const bool loading = distance(s) < d_before && r.overlap >= r.delta_max * (1 - 1e-12);
        if (loading && r.delta_max < law.delta_max_star) {
          ASSERT_GT(f_n, 0.0) << "step " << i;
        }
      }
    }
    EXPECT_GT(max_overlap, 0.0);
  }
}
