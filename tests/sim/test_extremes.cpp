// Runs at the edges of what users ask for (issue 8): strong cohesion from overlapping random
// states, compression to nu = 0.82, size ratio 10, dt at 0.9 of the stability limit, overdamped
// contacts, N = 1 and 2 in a periodic box, a dilute packing without contacts, all particles
// rattlers. Every run checks at every step: nothing non-finite, no particle lost (count, mass,
// every position inside the box); and every 10 steps the energy budget
//   W_deformation = dE_kin + dE_rot + dE_elastic(incl. adhesive) + D_counted
// (D_counted: System::dissipated_energy, summed term by term) within the tolerance of its case,
// relative to the energy throughput E_mech(0) + |W| + D. The tolerances are docs/reliability.md's.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "sim/contact/stability_limit.hpp"
#include "sim/engine/initial_packing.hpp"
#include "sim/engine/observables.hpp"
#include "sim/engine/system.hpp"

using namespace mm::sim;

namespace {

ContactParams paper_law(double kc_over_k = 20.0) {
  ContactParams p;  // the defaults are Table 1
  p.kc_over_k = kc_over_k;
  return p;
}

struct Checked {
  double worst_budget = 0.0;  // max |budget error| / throughput
  double throughput = 0.0;
  std::int64_t steps = 0;
};

double mechanical_energy(const System& s) {
  return s.kinetic_energy() + s.rotational_energy() + s.last_sums().elastic_energy;
}

// Checks the state after every step; `phases` = (true strain rate, steps).
Checked run_checked(System& s, const std::vector<std::pair<double, int>>& phases) {
  const std::size_t n = s.particles().size();
  double mass0 = 0.0;
  for (double m : s.particles().mass) mass0 += m;
  // from the current state (the constructor's measured evaluation for a new system)
  const double e0 = mechanical_energy(s), w0 = s.deformation_work(), d0 = s.dissipated_energy();
  Checked c;
  ContactPairs pairs;
  for (const auto& [rate, steps] : phases) {
    s.set_strain_rate(rate);
    for (int k = 0; k < steps; ++k) {
      const bool measure = (k + 1) % 10 == 0 || k + 1 == steps;
      s.step(measure, nullptr, measure ? &pairs : nullptr);
      ++c.steps;
      const Particles& p = s.particles();
      const double L = s.box().length;
      EXPECT_EQ(p.size(), n);
      double mass = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        mass += p.mass[i];
        const double sum = p.vx[i] + p.vy[i] + p.vz[i] + p.fx[i] + p.fy[i] + p.fz[i] +
                           (p.has_rotation() ? p.wx[i] + p.wy[i] + p.wz[i] + p.tx[i] + p.ty[i] + p.tz[i] : 0.0);
        if (!std::isfinite(sum)) {
          ADD_FAILURE() << "non-finite state of particle " << i << " at step " << s.step_count();
          return c;
        }
        for (double x : {p.x[i], p.y[i], p.z[i]})
          if (!(x >= 0.0 && x < L)) {
            ADD_FAILURE() << "particle " << i << " outside the box at step " << s.step_count() << ": " << x;
            return c;
          }
      }
      EXPECT_EQ(mass, mass0);
      if (!measure) continue;
      const double w = s.deformation_work() - w0, d = s.dissipated_energy() - d0;
      const double error = w - (mechanical_energy(s) - e0) - d;
      c.throughput = std::max(c.throughput, e0 + std::abs(w) + d);
      if (c.throughput > 0.0) c.worst_budget = std::max(c.worst_budget, std::abs(error) / c.throughput);
      for (const auto& [name, value] : observable_columns(measure_observables(s, &pairs), e0))
        if (!std::isfinite(value)) {
          ADD_FAILURE() << "observable " << name << " is " << value << " at step " << s.step_count();
          return c;
        }
    }
  }
  return c;
}

System random_system(const ContactParams& law, std::int64_t count, double nu, double a_min,
                     double a_max, double dt, std::uint64_t seed = 7, double speed = 0.0) {
  ParticleSpec spec;
  spec.count = count;
  spec.radius_min = a_min;
  spec.radius_max = a_max;
  spec.initial_volume_fraction = nu;
  spec.seed = seed;
  InitialState init = random_packing(spec, law.frictional());
  std::mt19937_64 rng(seed + 1);
  std::normal_distribution<double> v(0.0, speed);
  for (std::size_t i = 0; i < init.particles.size() && speed > 0; ++i) {
    init.particles.vx[i] = v(rng);
    init.particles.vy[i] = v(rng);
    init.particles.vz[i] = v(rng);
  }
  return System(std::move(init.particles), init.box_length, law, dt, 0.3);
}

// The rate that takes the volume fraction from nu0 to nu1 in `steps` steps.
double rate_to(double nu0, double nu1, int steps, double dt) {
  return std::log(nu0 / nu1) / 3.0 / (steps * dt);
}

void report(const char* name, const Checked& c, double tolerance) {
  std::cout << "[extreme] " << name << ": " << c.steps << " steps, budget error "
            << c.worst_budget << " of throughput " << c.throughput << " (tolerance " << tolerance << ")\n";
  EXPECT_LT(c.worst_budget, tolerance) << name;
}

}  // namespace

TEST(Extremes, StrongCohesionFromOverlappingRandomClusters) {
  System s = random_system(paper_law(20.0), 300, 0.3, 0.5, 1.5, 0.0037);
  ASSERT_GT(s.last_sums().contacts, 20u);  // the random state overlaps: clusters form
  report("kc/k=20 clusters", run_checked(s, {{0.0, 3000}}), 6e-3);
}

// The budget error is the integrator's, not a missing term: it is first order in dt (the
// dashpots see the lagging half-step velocity), so halving dt halves it.
TEST(Extremes, BudgetErrorIsFirstOrderInTheTimeStep) {
  double error[2];
  for (int h = 0; h < 2; ++h) {
    const double dt = 0.0037 / (1 << h);
    System s = random_system(paper_law(20.0), 300, 0.3, 0.5, 1.5, dt);
    error[h] = run_checked(s, {{0.0, 2000 << h}}).worst_budget;
  }
  std::cout << "[extreme] budget error at dt and dt/2: " << error[0] << ", " << error[1] << "\n";
  EXPECT_GT(error[0] / error[1], 1.7);
}

TEST(Extremes, CompressionToVolumeFraction082) {
  System s = random_system(paper_law(20.0), 300, 0.3, 0.5, 1.5, 0.0037);
  const Checked c = run_checked(s, {{rate_to(0.3, 0.82, 6000, 0.0037), 6000}, {0.0, 500}});
  EXPECT_NEAR(s.volume_fraction(), 0.82, 1e-9);
  report("compression to 0.82", c, 8e-3);
}

TEST(Extremes, SizeRatioTen) {
  const double dt = 0.0037;
  ASSERT_LT(dt, time_step_limit(paper_law(), 0.15, 2000.0).dt_max);
  System s = random_system(paper_law(5.0), 300, 0.3, 0.15, 1.5, dt);
  const Checked c = run_checked(s, {{rate_to(0.3, 0.65, 4000, dt), 4000}});
  EXPECT_NEAR(s.volume_fraction(), 0.65, 1e-9);
  report("a_max/a_min = 10", c, 1.2e-2);
}

TEST(Extremes, TimeStepAtNineTenthsOfTheLimitInACollidingGas) {
  const ContactParams law = paper_law(20.0);
  const double dt = 0.9 * time_step_limit(law, 0.5, 2000.0).dt_max;
  System s = random_system(law, 150, 0.05, 0.5, 1.5, dt, 11, 0.5);
  report("dt = 0.9 limit", run_checked(s, {{0.0, 3000}}), 0.15);
}

TEST(Extremes, OverdampedContacts) {
  ContactParams law = paper_law(20.0);
  // zeta = 1.5 for the heaviest pair (radii 1.5), ~8 for the lightest: every contact overdamped
  const double m_heavy = 2000.0 * 4.0 / 3.0 * M_PI * std::pow(1.5, 3);
  law.gamma_n = 2.0 * 1.5 * std::sqrt(law.k * 0.5 * m_heavy);
  const double dt = 0.02 * time_step_limit(law, 0.5, 2000.0).dt_max;
  System s = random_system(law, 300, 0.3, 0.5, 1.5, dt);
  const Checked c = run_checked(s, {{rate_to(0.3, 0.64, 3000, dt), 3000}});
  report("overdamped", c, 1e-3);
}

TEST(Extremes, OneParticleCrossesThePeriodicBoundariesAndTwoCollideThroughThem) {
  const ContactParams law = paper_law(20.0);
  Particles one;
  one.resize(1, true);
  one.radius = {1.0};
  one.x = {9.5};
  one.y = {0.2};
  one.z = {5.0};
  one.vx = {3.0};
  one.vy = {-1.0};
  one.vz = {0.3};
  one.wz = {2.0};
  one.id = {1};
  one.set_solid_spheres(2000.0);
  System s1(std::move(one), 10.0, law, 0.0037, 0.3);
  report("N = 1", run_checked(s1, {{0.0, 5000}}), 2e-5);

  Particles two;
  two.resize(2, true);
  two.radius = {1.0, 0.5};
  two.x = {0.6, 9.0};  // 1.6 apart through x = 0
  two.y = {5.0, 5.1};
  two.z = {5.0, 5.0};
  two.vx = {-0.5, 0.5};
  two.wy = {1.0, 0.0};
  two.id = {1, 2};
  two.set_solid_spheres(2000.0);
  System s2(std::move(two), 10.0, law, 0.0037, 0.3);
  const Checked c = run_checked(s2, {{0.0, 4000}});
  report("N = 2", c, 7e-3);
  EXPECT_GT(s2.dissipated_energy(), 0.0);
}

TEST(Extremes, ABoxSmallerThanTwoDiametersIsRefusedNotSimulatedWrong) {
  // Minimum image misses contacts once L < 2 (a_i + a_j) (or a particle overlaps its own image,
  // L < 2 a): N = 1 compressed towards nu = 0.82, L -> 1.72 a.
  Particles one;
  one.resize(1, false);
  one.radius = {1.0};
  one.x = one.y = one.z = {2.0};
  one.id = {1};
  one.set_solid_spheres(2000.0);
  ContactParams law = paper_law(0.0);
  law.mu_s = law.mu_d = 0.0;
  System s(std::move(one), 8.0, law, 0.0037, 0.3);
  s.set_strain_rate(rate_to(s.volume_fraction(), 0.82, 1000, 0.0037));
  try {
    for (int k = 0; k < 1000; ++k) s.step();
    FAIL() << "a box of length " << s.box().length << " was simulated";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("minimum image"), std::string::npos) << e.what();
    EXPECT_GE(s.box().length, 2.0);
  }
}

TEST(Extremes, DilutePackingWithoutContacts) {
  // 27 spheres of random radii on a 3x3x3 grid of spacing 10, compressed by 2^(1/3): never touch
  ParticleSpec spec;
  spec.count = 27;
  spec.initial_volume_fraction = 0.1;  // only for the radii; the positions are the grid's
  InitialState init = random_packing(spec, true);
  for (std::size_t i = 0; i < 27; ++i) {
    init.particles.x[i] = 5.0 + 10.0 * (i % 3);
    init.particles.y[i] = 5.0 + 10.0 * (i / 3 % 3);
    init.particles.z[i] = 5.0 + 10.0 * (i / 9);
  }
  System still(std::move(init.particles), 30.0, paper_law(), 0.0037, 0.3);
  const double nu0 = still.volume_fraction();
  ASSERT_EQ(still.last_sums().contacts, 0u);
  const Checked c = run_checked(still, {{rate_to(nu0, 2 * nu0, 1000, 0.0037), 1000}});
  EXPECT_EQ(still.last_sums().contacts, 0u);
  EXPECT_EQ(still.deformation_work(), 0.0);
  EXPECT_EQ(c.worst_budget, 0.0);
  const Observables o = measure_observables(still);
  EXPECT_EQ(o.p, 0.0);
  EXPECT_EQ(o.c, 0.0);
  EXPECT_EQ(o.c4_star, 0.0);
  EXPECT_EQ(o.fraction[0], 1.0);
}

TEST(Extremes, AllParticlesRattlers) {
  // A colliding dilute gas: contacts come and go, no particle ever has 4 (C4* has no particles).
  System s = random_system(paper_law(20.0), 200, 0.05, 0.5, 1.5, 0.0037, 3, 0.3);
  std::size_t seen_contacts = 0;
  Checked total;
  for (int block = 0; block < 20; ++block) {
    const Checked c = run_checked(s, {{0.0, 100}});
    total.worst_budget = std::max(total.worst_budget, c.worst_budget);
    total.steps += c.steps;
    total.throughput = c.throughput;
    const Observables o = measure_observables(s);
    seen_contacts += o.contacts;
    EXPECT_EQ(o.n4_fraction, 0.0);
    EXPECT_EQ(o.c4_star, 0.0);
  }
  EXPECT_GT(seen_contacts, 0u);
  report("all rattlers", total, 2e-3);
}
