// `[particles] replicate`: n^3 copies of a periodic state are the same packing per particle, so
// a replicated dense state has the original's volume fraction, pressure and coordination.
#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>

#include "csv_rows.hpp"
#include "sim/engine/initial_packing.hpp"
#include "sim/engine/scene_runner.hpp"
#include "sim/scene/scene.hpp"
#include "../common/temp_path.hpp"

using namespace mm::sim;

TEST(Replicate, CopiesAreShiftedByTheOldBoxAndKeepTheirState) {
  ParticleSpec spec;
  spec.count = 40;
  spec.seed = 9;
  InitialState one = random_packing(spec, true);
  for (std::size_t i = 0; i < one.particles.size(); ++i) {
    one.particles.vx[i] = 0.1 * static_cast<double>(i);
    one.particles.wz[i] = -0.2 * static_cast<double>(i);
  }
  const InitialState three = replicate(one, 3);
  const std::size_t n = one.particles.size();
  ASSERT_EQ(three.particles.size(), 27 * n);
  EXPECT_DOUBLE_EQ(three.box_length, 3 * one.box_length);
  std::set<std::int64_t> ids(three.particles.id.begin(), three.particles.id.end());
  EXPECT_EQ(ids.size(), 27 * n);
  const std::size_t copy = 2 * 9 + 0 * 3 + 1;  // (a, b, c) = (2, 0, 1)
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = copy * n + i;
    EXPECT_DOUBLE_EQ(three.particles.x[j], one.particles.x[i] + 2 * one.box_length);
    EXPECT_DOUBLE_EQ(three.particles.y[j], one.particles.y[i]);
    EXPECT_DOUBLE_EQ(three.particles.z[j], one.particles.z[i] + one.box_length);
    EXPECT_EQ(three.particles.radius[j], one.particles.radius[i]);
    EXPECT_EQ(three.particles.mass[j], one.particles.mass[i]);
    EXPECT_EQ(three.particles.inv_inertia[j], one.particles.inv_inertia[i]);
    EXPECT_EQ(three.particles.vx[j], one.particles.vx[i]);
    EXPECT_EQ(three.particles.wz[j], one.particles.wz[i]);
  }
  EXPECT_THROW(replicate(one, 0), std::invalid_argument);
  InitialState zero_based = one;  // ids from 0 (and a gap): still unique in the copies
  for (std::size_t i = 0; i < n; ++i) zero_based.particles.id[i] = static_cast<std::int64_t>(i < 5 ? i : i + 100);
  const InitialState eight = replicate(zero_based, 2);
  EXPECT_EQ(std::set<std::int64_t>(eight.particles.id.begin(), eight.particles.id.end()).size(), 8 * n);
  const InitialState frictionless = replicate(random_packing(spec, false), 2);
  EXPECT_TRUE(frictionless.particles.wx.empty());
  EXPECT_EQ(frictionless.particles.size(), 8 * n);
}

TEST(Replicate, ADenseStateCopiedEightTimesHasTheSamePressureAndCoordination) {
  // A frictional cohesive packing squeezed past jamming, then one relaxation step from its last
  // frame, alone and as 2 x 2 x 2 copies.
  Scene dense;
  dense.path = "test";
  dense.particles.count = 400;
  dense.particles.seed = 11;
  dense.contact.kc_over_k = 2.0;
  dense.contact.mu_s = dense.contact.mu_d = 0.5;
  dense.integration.dt = 0.0037;
  Phase squeeze;
  squeeze.kind = PhaseKind::compress;
  squeeze.to = 0.72;
  squeeze.duration = 40.0;
  dense.protocol = {squeeze};
  const mm::test::TempDir made("mm_replicate_dense"), alone("mm_replicate_one"), copies("mm_replicate_eight");
  run_scene(dense, {made.string(), false, false});

  Scene again = dense;
  again.particles = ParticleSpec{};
  again.particles.from = (made / "trajectory.h5").string();
  Phase relax;
  relax.kind = PhaseKind::relax;
  relax.duration = 0.0037 * 3;
  again.protocol = {relax};
  again.output.observables_every = 1;
  run_scene(again, {alone.string(), false, false});
  again.particles.replicate = 2;
  run_scene(again, {copies.string(), false, false});

  const auto one = mm::sim::test::read_csv_rows((alone / "observables.csv").string());
  const auto eight = mm::sim::test::read_csv_rows((copies / "observables.csv").string());
  ASSERT_EQ(one.size(), eight.size());
  ASSERT_GE(one.size(), 3u);
  for (std::size_t r = 0; r < one.size(); ++r) {
    const auto& a = one[r];
    const auto& b = eight[r];
    SCOPED_TRACE("row " + std::to_string(r));
    EXPECT_NEAR(std::stod(b.at("nu")), std::stod(a.at("nu")), 1e-11);
    EXPECT_GT(std::stod(a.at("p")), 0.0);  // past jamming: a real contact network
    EXPECT_NEAR(std::stod(b.at("p")), std::stod(a.at("p")), 1e-9 * std::stod(a.at("p")));
    EXPECT_NEAR(std::stod(b.at("c")), std::stod(a.at("c")), 1e-12);
    EXPECT_EQ(std::stol(b.at("contacts")), 8 * std::stol(a.at("contacts")));
    EXPECT_NEAR(std::stod(b.at("e_elastic")), 8 * std::stod(a.at("e_elastic")), 1e-9 * std::stod(b.at("e_elastic")));
  }
}

// replicate = 300 of 100 particles (2.7e9) ended in a bare std::bad_alloc: capped as `count` is.
TEST(Replicate, MoreCopiesThanAScenesParticleCapAreRefusedNamingReplicate) {
  ParticleSpec spec;
  spec.count = 100;
  const InitialState state = random_packing(spec, false);
  try {
    replicate(state, 300);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("[particles] replicate = 300"), std::string::npos) << m;
    EXPECT_NE(m.find("2.7e+09 particles, more than the 100000000"), std::string::npos) << m;
  }
}
