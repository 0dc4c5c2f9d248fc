// Head-on collisions of two spheres integrated with the engine's velocity Verlet, against the
// analytic restitution coefficients and the capture velocity of the adhesive law.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/contact/luding_normal.hpp"
#include "two_particle_setup.hpp"

using namespace mm::sim;
using namespace mm::sim::test;

namespace {
ContactParams linear_viscous(double gamma) {
  ContactParams p;
  p.k1_over_k = 1.0;
  p.kc_over_k = 0.0;
  p.gamma_n = gamma;
  p.mu_s = p.mu_d = 0.0;
  p.kt_over_k = 0.0;
  p.gammab_over_gamma = p.gammabr_over_gamma = p.gammat_over_gamma = 0.0;
  return p;
}
}  // namespace

TEST(TwoParticleCollision, LinearViscousRestitutionMatchesExpOfMinusPiEtaOverOmega) {
  for (double gamma : {100.0, 1000.0}) {  // Table 1: gamma = 1000
    for (const Pair pair : {Pair{1.0, 1.0}, Pair{0.5, 1.5}}) {
      const ContactParams p = linear_viscous(gamma);
      const double m_r = pair.reduced_mass();
      const double eta = gamma / (2.0 * m_r);
      const double omega = std::sqrt(p.k / m_r - eta * eta);
      const double e_exact = std::exp(-std::numbers::pi * eta / omega);
      const double dt = contact_time(p.k, gamma, m_r) / 50.0;
      System s = make_collision(pair, p, dt, 0.1);
      bool separated = false;
      const double v_after = collide(s, 100000, &separated);
      ASSERT_TRUE(separated);
      EXPECT_NEAR(v_after / 0.1, e_exact, 1e-3) << "gamma " << gamma << " a1 " << pair.a1;
    }
  }
}

// Strong damping (eta/omega = 0.12): the dashpot sees the half-step velocity, as in LAMMPS
// nve/sphere, so the restitution error is first order in dt. It must halve with dt.
TEST(TwoParticleCollision, StronglyDampedRestitutionConvergesAtFirstOrder) {
  const ContactParams p = linear_viscous(3000.0);
  const Pair pair{0.5, 1.5};
  const double m_r = pair.reduced_mass();
  const double eta = p.gamma_n / (2.0 * m_r);
  const double omega = std::sqrt(p.k / m_r - eta * eta);
  const double e_exact = std::exp(-std::numbers::pi * eta / omega);
  // Averaged over where in a step the contact starts, to see the integrator, not the onset.
  double err[3];
  for (int level = 0; level < 3; ++level) {
    const double dt = contact_time(p.k, p.gamma_n, m_r) / (50.0 * (1 << level));
    double sum = 0.0;
    const int phases = 8;
    for (int k = 0; k < phases; ++k) {
      System s = make_collision(pair, p, dt, 0.1, 0.1 * dt * (k + 0.5) / phases);
      sum += collide(s, 1000000) / 0.1 - e_exact;
    }
    err[level] = std::abs(sum / phases);
  }
  EXPECT_LT(err[0], 1e-2);
  EXPECT_NEAR(err[1] / err[0], 0.5, 0.1) << err[0] << " " << err[1];
  EXPECT_NEAR(err[2] / err[1], 0.5, 0.1) << err[1] << " " << err[2];
}

TEST(TwoParticleCollision, ElastoPlasticRestitutionIsSqrtK1OverK2) {
  ContactParams p = linear_viscous(0.0);
  p.k1_over_k = 0.666;
  const Pair pair{1.0, 1.0};
  const double m_r = pair.reduced_mass();
  const LudingPairLaw law(p, 0.5);
  for (double v0 : {0.1, 0.3, 0.5, 1.0}) {  // 1.0 reaches beyond delta_max*: k2 = k2hat
    const double delta_max = v0 * std::sqrt(m_r / p.k1());  // (1/2) k1 dmax^2 = (1/2) m_r v0^2
    const double dm_used = std::min(delta_max, law.delta_max_star);
    double e_exact = std::sqrt(p.k1() / law.k2(dm_used));
    if (delta_max > law.delta_max_star) {
      // Beyond delta_max*: k1 loading to delta*, then k2hat; energy bookkeeping by hand.
      const double ds = law.delta_max_star, d0 = law.delta_0(ds);
      const double e_in = 0.5 * m_r * v0 * v0;
      const double e_star = 0.5 * p.k1() * ds * ds;
      const double f_star = p.k1() * ds;
      // on the k2hat line from ds: f = f_star + k (d - ds); energy absorbed up to d_top
      const double x = (-f_star + std::sqrt(f_star * f_star + 2 * p.k * (e_in - e_star))) / p.k;
      const double e_back = 0.5 * p.k * (ds + x - d0) * (ds + x - d0);
      e_exact = std::sqrt(e_back / e_in);
    }
    const double dt = contact_time(p.k1(), 0.0, m_r) / 200.0;
    System s = make_collision(pair, p, dt, v0);
    bool separated = false;
    const double v_after = collide(s, 200000, &separated);
    ASSERT_TRUE(separated);
    EXPECT_NEAR(v_after / v0, e_exact, 1e-3) << "v0 " << v0;
  }
}

namespace {
// Kinetic energy left at separation for an undamped adhesive collision at approach speed v0:
// the k2 line gives back (1/2) k2 ((dmax - d0)^2 - (dmin - d0)^2), the adhesive branch takes
// (1/2) kc dmin^2. A negative result means the pair cannot separate: it sticks.
double energy_at_separation(const ContactParams& p, const LudingPairLaw& law, double m_r, double v0) {
  const double dmax = v0 * std::sqrt(m_r / p.k1());
  const double k2 = law.k2(dmax), d0 = law.delta_0(dmax), dmin = law.delta_min(dmax);
  return 0.5 * k2 * ((dmax - d0) * (dmax - d0) - (dmin - d0) * (dmin - d0)) -
         0.5 * p.kc() * dmin * dmin;
}
}  // namespace

// In the Luding law adhesion grows with plastic deformation, so an undamped pair sticks ABOVE a
// threshold speed (k2 interpolated: soft, almost elastic contacts at low speed). Sticking at all
// needs k2 > 3 k1 when kc = k2 (the attractive work is at most (k2-k1)^2/(4 k2) dmax^2 against the
// returned k1^2/k2 dmax^2): with the paper's k1/k = 0.666 a head-on pair never sticks without
// viscous loss. Here k1/k = 0.2, kc/k = 1.
TEST(TwoParticleCollision, AdhesivePairSticksExactlyWhereTheLawPredicts) {
  ContactParams p = linear_viscous(0.0);
  p.k1_over_k = 0.2;
  p.kc_over_k = 1.0;
  const Pair pair{1.0, 1.0};
  const double m_r = pair.reduced_mass();
  const LudingPairLaw law(p, 0.5);
  const double v_star_max = law.delta_max_star * std::sqrt(p.k1() / m_r);  // reaches delta_max*
  double lo = 1e-3 * v_star_max, hi = v_star_max;
  ASSERT_GT(energy_at_separation(p, law, m_r, lo), 0.0);
  ASSERT_LT(energy_at_separation(p, law, m_r, hi), 0.0);
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (energy_at_separation(p, law, m_r, mid) > 0 ? lo : hi) = mid;
  }
  const double v_capture = 0.5 * (lo + hi);
  const double dt = contact_time(p.k, 0.0, m_r) / 200.0;
  for (double factor : {1.05, 1.2}) {
    System s = make_collision(pair, p, dt, factor * v_capture, 1e-9);
    bool separated = true;
    collide(s, 40000, &separated);
    EXPECT_FALSE(separated) << "v0 = " << factor << " v_c separated";
  }
  for (double factor : {0.5, 0.9}) {
    System s = make_collision(pair, p, dt, factor * v_capture, 1e-9);
    bool separated = false;
    const double v_after = collide(s, 40000, &separated);
    EXPECT_TRUE(separated) << "v0 = " << factor << " v_c stuck";
    const double e_left = energy_at_separation(p, law, m_r, factor * v_capture);
    EXPECT_NEAR(0.5 * m_r * v_after * v_after, e_left, 0.02 * e_left) << factor;
  }
}

TEST(TwoParticleCollision, PaperParametersNeverStickHeadOnWithoutViscousLoss) {
  for (double kc_over_k : {1.0, 5.0, 20.0}) {
    ContactParams p = linear_viscous(0.0);
    p.k1_over_k = 0.666;
    p.kc_over_k = kc_over_k;
    const Pair pair{1.0, 1.0};
    const double m_r = pair.reduced_mass();
    const LudingPairLaw law(p, 0.5);
    const double v0 = 0.5 * law.delta_max_star * std::sqrt(p.k1() / m_r);
    const double e_left = energy_at_separation(p, law, m_r, v0);
    ASSERT_GT(e_left, 0.0);
    System s = make_collision(pair, p, contact_time(p.k, 0.0, m_r) / 200.0, v0, 1e-9);
    bool separated = false;
    const double v_after = collide(s, 40000, &separated);
    ASSERT_TRUE(separated) << kc_over_k;
    EXPECT_NEAR(0.5 * m_r * v_after * v_after, e_left, 0.02 * e_left) << kc_over_k;
  }
}

TEST(TwoParticleCollision, BackgroundDampingDecaysFreeMotionExponentially) {
  ContactParams p = linear_viscous(1000.0);
  p.gammab_over_gamma = 0.15;
  const Pair pair{1.0, 1.0};
  System s = make_collision(pair, p, 1e-3, 0.01, 5.0);  // far apart: free flight
  const double v0 = s.particles().vx[0];
  const int steps = 2000;
  for (int i = 0; i < steps; ++i) s.step();
  const double rate = p.gamma_b() / pair.m1();
  EXPECT_NEAR(s.particles().vx[0] / v0, std::exp(-rate * steps * 1e-3), 1e-6);
}
