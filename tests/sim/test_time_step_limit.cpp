// The time-step limit (sim/contact/stability_limit.hpp) against measured instabilities of the
// engine: a pressed two-particle contact is stable at 0.98 of the predicted limit and blows up at
// 1.02 of it, for the normal mode (undamped, and with dashpot + background damping) and for the
// tangential/rotational mode; scenes above the limit are refused when loaded.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <fmt/format.h>
#include <fstream>

#include "sim/contact/luding_normal.hpp"
#include "sim/contact/stability_limit.hpp"
#include "sim/scene/scene.hpp"
#include "sim/scene/toml_table.hpp"
#include "two_particle_setup.hpp"
#include "../common/temp_path.hpp"

using namespace mm::sim;
using namespace mm::sim::test;

namespace {

// Luding law in its limit regime with strong adhesion: a pair started at rest at overlap
// delta_max* oscillates on one straight line of slope k2hat (attractive below delta_0), so the
// normal motion is an exact linear oscillator about delta_0 = 0.8 delta_max*.
ContactParams pressed_pair_law() {
  ContactParams p;
  p.k1_over_k = 0.2;
  p.kc_over_k = 20.0;
  p.phi_f = 0.05;
  p.gamma_n = 0.0;
  p.mu_s = p.mu_d = 0.0;
  p.kt_over_k = 0.0;
  p.gammat_over_gamma = p.gammab_over_gamma = p.gammabr_over_gamma = 0.0;
  return p;
}

const Pair smallest{0.5, 0.5, 2000.0};

struct Excursion {
  double worst = 0.0;   // largest |delta - delta_0| (normal) or |v_y| (tangential) seen
  bool finite = true;
  bool in_contact = true;
};

Excursion run_pressed_pair(const ContactParams& params, double dt, int steps, double tangential_speed) {
  const LudingPairLaw law(params, 0.25);
  const double dmax_star = law.delta_max_star;
  System s = make_collision(smallest, params, dt, 0.0, -dmax_star);
  s.particles().vy[0] = tangential_speed;
  s.particles().vy[1] = -tangential_speed;
  const double delta0 = law.delta_0(dmax_star);
  Excursion e;
  for (int i = 0; i < steps; ++i) {
    s.step();
    const auto& p = s.particles();
    if (!std::isfinite(p.x[0] + p.x[1] + p.vx[0] + p.vy[0] + p.vy[1])) {
      e.finite = false;
      break;
    }
    const double delta = 1.0 - distance(s);
    if (delta <= 0.0) e.in_contact = false;
    e.worst = std::max(e.worst, tangential_speed > 0 ? std::abs(p.vy[0]) : std::abs(delta - delta0));
    if (!e.in_contact) break;
  }
  return e;
}

}  // namespace

TEST(TimeStepLimit, ModeLimitSolvesTheStabilityCondition) {
  EXPECT_DOUBLE_EQ(mode_time_step_limit(4.0, 0.0), 1.0);  // 2/omega
  EXPECT_DOUBLE_EQ(mode_time_step_limit(0.0, 4.0), 0.5);  // 2/g, a free dashpot
  for (const double g : {0.1, 1.0, 30.0}) {
    const double dt = mode_time_step_limit(9.0, g);
    EXPECT_NEAR(9.0 * dt * dt + 2.0 * g * dt, 4.0, 1e-12) << g;
  }
}

TEST(TimeStepLimit, NormalModeIsStableJustBelowAndBlowsUpJustAboveTheLimit) {
  const ContactParams undamped = pressed_pair_law();
  ContactParams damped = undamped;  // zeta = 0.5 from the dashpot, plus background damping
  damped.gamma_n = std::sqrt(undamped.k * smallest.reduced_mass());
  damped.gammab_over_gamma = 0.5;
  const double amplitude = 0.2 * LudingPairLaw(undamped, 0.25).delta_max_star;
  for (const ContactParams& params : {undamped, damped}) {
    const TimeStepLimit limit = time_step_limit(params, smallest.a1, smallest.density);
    EXPECT_EQ(limit.governing, "normal");
    const Excursion below = run_pressed_pair(params, 0.98 * limit.dt_max, 3000, 0.0);
    EXPECT_TRUE(below.finite && below.in_contact) << params.gamma_n;
    EXPECT_LT(below.worst, amplitude * (1 + 1e-9)) << "gamma_n " << params.gamma_n;
    const Excursion above = run_pressed_pair(params, 1.02 * limit.dt_max, 3000, 0.0);
    EXPECT_TRUE(!above.finite || !above.in_contact || above.worst > 5 * amplitude)
        << "gamma_n " << params.gamma_n << ": no instability above the limit, worst " << above.worst;
  }
  // The bound with damping is the tighter one, and the pair without it sits at 2/omega_0.
  const double omega0 = std::sqrt(undamped.k / smallest.reduced_mass());
  EXPECT_NEAR(time_step_limit(undamped, 0.5, 2000.0).dt_max, 2.0 / omega0, 1e-15);
  EXPECT_LT(time_step_limit(damped, 0.5, 2000.0).dt_max, 0.7 * 2.0 / omega0);
}

TEST(TimeStepLimit, TangentialRotationalModeGovernsAStiffTangentialSpring) {
  ContactParams params = pressed_pair_law();
  params.mu_s = params.mu_d = 1e3;                      // never slides ...
  params.coulomb_normal = CoulombNormal::repulsive;     // ... against f_n + kc delta >> 0
  params.kt_over_k = 1.0;                               // omega_t^2 = 3.5 kt/m_r > k/m_r
  params.tangential_arm = TangentialArm::radius;        // arm a: 1/m_t = 7/m exactly
  const TimeStepLimit limit = time_step_limit(params, smallest.a1, smallest.density);
  ASSERT_EQ(limit.governing, "tangential (rotational)");
  EXPECT_NEAR(limit.tangential * std::sqrt(3.5 * params.kt() / smallest.reduced_mass()), 2.0, 1e-12);
  const double v = 1e-4;
  const Excursion below = run_pressed_pair(params, 0.98 * limit.dt_max, 3000, v);
  EXPECT_TRUE(below.finite && below.in_contact);
  EXPECT_LT(below.worst, 100 * v);
  const Excursion above = run_pressed_pair(params, 1.02 * limit.dt_max, 3000, v);
  EXPECT_TRUE(!above.finite || above.worst > 1e4 * v) << above.worst;
}

namespace {
std::string scene_with(const std::string& name, const std::string& integration) {
  static const mm::test::TempDir dir("mm_dt_scenes");  // removed when the program exits
  const auto path = dir / (name + ".toml");
  std::ofstream(path) << "[particles]\ncount = 10\nradius_min = 0.5\nradius_max = 1.5\n"
                         "density = 2000.0\ninitial_volume_fraction = 0.3\n\n"
                         "[contact]\nk = 1.5e5\ngamma_n = 1000.0\n\n"
                         "[integration]\n" << integration
                      << "\n[[protocol]]\nkind = \"relax\"\nduration = 1.0\n";
  return path.string();
}
std::string load_error(const std::string& path) {
  try {
    read_scene(path);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(TimeStepLimit, SceneAboveTheLimitIsRefusedAtLoadWithTheLimitAndTheLineOfDt) {
  ContactParams c;
  c.k1_over_k = 1.0;
  c.kt_over_k = 0.0;
  c.mu_s = c.mu_d = 0.0;
  c.gammat_over_gamma = c.gammab_over_gamma = c.gammabr_over_gamma = 0.0;
  const double limit = time_step_limit(c, 0.5, 2000.0).dt_max;
  const std::string e = load_error(scene_with("above", "skin = 0.3\ndt = 0.2\n"));
  EXPECT_NE(e.find("above.toml:14:"), std::string::npos) << e;  // the line of `dt`
  EXPECT_NE(e.find(fmt::format("{:.6g}", limit)), std::string::npos) << e;
  EXPECT_NE(e.find("force_dt"), std::string::npos) << e;
  const std::string by_tc = load_error(scene_with("tc", "dt_over_tc = 1.0\n"));
  EXPECT_NE(by_tc.find("tc.toml:13:"), std::string::npos) << by_tc;
  EXPECT_NE(by_tc.find("dt_over_tc"), std::string::npos) << by_tc;
  EXPECT_EQ(load_error(scene_with("forced", "dt = 0.2\nforce_dt = true\n")), "");
  EXPECT_EQ(load_error(scene_with("below", fmt::format("dt = {}\n", 0.999 * limit))), "");
}

TEST(TimeStepLimit, ThePapersTimeStepIsAFewPercentOfItsLimit) {
  const Scene paper = read_scene(std::string(MM_SOURCE_DIR) + "/data/scenes/paper.toml");
  const TimeStepLimit limit = time_step_limit(paper.contact, paper.particles.radius_min, paper.particles.density);
  const double fraction = *paper.integration.dt / limit.dt_max;
  RecordProperty("paper_dt_fraction_of_limit", fmt::format("{:.4f}", fraction));
  EXPECT_GT(fraction, 0.03);
  EXPECT_LT(fraction, 0.04);
}

#include "sim/engine/initial_packing.hpp"

// Many-body modes: in a dense packing a light particle pressed by several neighbours vibrates
// faster than any pair, so the pair limit is necessary, not sufficient. A frictionless elastic
// packing squeezed to nu = 0.7 and relaxed is run 2000 steps at fractions of the pair limit:
// undamped it blows up below the limit (stable at 0.7, E_kin x 1e3 at 0.8, x 1e4 at 1.0);
// with Table 1's dashpot gamma_n = 1000 it stays stable up to the limit (docs/reliability.md).
TEST(TimeStepLimit, DensePackingAgainstThePairLimit) {
  ContactParams law;
  law.k1_over_k = 1.0;
  law.mu_s = law.mu_d = 0.0;
  ParticleSpec spec;
  spec.count = 300;
  spec.initial_volume_fraction = 0.3;
  InitialState init = random_packing(spec, false);
  System prep(init.particles, init.box_length, law, 0.0037, 0.3);
  const int squeeze = 3000;
  prep.set_strain_rate(std::log(0.3 / 0.7) / 3.0 / (squeeze * 0.0037));
  for (int k = 0; k < squeeze; ++k) prep.step();
  prep.set_strain_rate(0.0);
  for (int k = 0; k < 1000; ++k) prep.step();
  struct Case { double gamma_n, fraction; bool stable; };
  for (const Case c : {Case{0.0, 0.6, true}, Case{0.0, 0.9, false}, Case{1000.0, 0.98, true}}) {
    law.gamma_n = c.gamma_n;
    const double limit = time_step_limit(law, 0.5, 2000.0).dt_max;
    System s(prep.particles(), prep.box().length, law, c.fraction * limit, 0.3);
    const double e0 = s.kinetic_energy() + s.last_sums().elastic_energy;
    double worst = 0.0;
    for (int k = 0; k < 2000 && std::isfinite(worst); ++k) {
      s.step();
      const double e = s.kinetic_energy();
      worst = std::isfinite(e) ? std::max(worst, e / e0) : INFINITY;
    }
    std::cout << "[dense] gamma_n " << c.gamma_n << ", dt = " << c.fraction
              << " of the pair limit: max E_kin/E_mech(0) = " << worst << "\n";
    if (c.stable) EXPECT_LT(worst, 2.0) << c.gamma_n << " " << c.fraction;
    else EXPECT_FALSE(worst < 100.0) << c.gamma_n << " " << c.fraction;
  }
}
