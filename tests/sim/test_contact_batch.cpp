// The batched force loop of ordinary steps (sim/engine/contact_batch) against the one-pass loop
// that measuring steps use: bit-identical forces, torques, contact history and sums, for every
// variant of the law, on a packing that has been compressed and expanded (loading, unloading,
// adhesive branch, sliding and broken contacts all present).
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

#include "sim/contact/luding_normal.hpp"
#include "sim/engine/contact_forces.hpp"
#include "sim/engine/initial_packing.hpp"
#include "sim/engine/system.hpp"

using namespace mm::sim;

namespace {

struct Variant {
  const char* name;
  double mu, k1_over_k, kc_over_k;
  AdhesiveUpdate update = AdhesiveUpdate::consistent_k2;
  CoulombNormal coulomb = CoulombNormal::total;
  TangentialArm arm = TangentialArm::contact_point;
};

// A state with history: compressed through contact, then expanded so that contacts unload,
// stick on the adhesive branch and break.
System worked_state(const ContactParams& params, std::int64_t count) {
  ParticleSpec spec;
  spec.count = count;
  spec.initial_volume_fraction = 0.55;
  spec.seed = 3;
  InitialState init = random_packing(spec, params.frictional());
  System s(std::move(init.particles), init.box_length, params, 0.0037, 0.3);
  s.set_strain_rate(-2e-2);
  for (int step = 0; step < 300; ++step) s.step();
  s.set_strain_rate(2e-2);
  for (int step = 0; step < 60; ++step) s.step();
  return s;
}

struct Evaluation {
  Particles p;
  NeighborList list;
  ForceSums sums;
};

// One force evaluation of the state s, with its list or an edited copy of it (the history).
Evaluation evaluate(const System& s, const NeighborList& list, bool one_pass, bool budget,
                    std::optional<bool> prefetch = std::nullopt) {
  Evaluation e{s.particles(), list, {}};
  ForceLoopOptions o;
  o.dt = s.dt();
  o.energy_budget = budget;
  o.one_pass = one_pass;
  o.prefetch = prefetch;
  ForceWorkspace ws;
  e.sums = compute_forces(e.p, e.list, s.box(), s.params(), o, ws);
  return e;
}

// Bitwise equality, element by element (EXPECT_EQ on doubles is exact).
template <typename T>
void expect_identical(const std::vector<T>& a, const std::vector<T>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ += !(a[i] == b[i]);
  EXPECT_EQ(differ, 0u) << what << ": " << differ << " of " << a.size() << " differ";
}

void expect_same_evaluation(const System& s, bool budget, const NeighborList& list,
                            std::optional<bool> prefetch = std::nullopt) {
  const Evaluation one = evaluate(s, list, true, budget), batched = evaluate(s, list, false, budget, prefetch);
  expect_identical(one.p.fx, batched.p.fx, "fx");
  expect_identical(one.p.fy, batched.p.fy, "fy");
  expect_identical(one.p.fz, batched.p.fz, "fz");
  expect_identical(one.p.tx, batched.p.tx, "tx");
  expect_identical(one.p.ty, batched.p.ty, "ty");
  expect_identical(one.p.tz, batched.p.tz, "tz");
  expect_identical(one.list.delta_max, batched.list.delta_max, "delta_max");
  expect_identical(one.list.xi_x, batched.list.xi_x, "xi_x");
  expect_identical(one.list.xi_y, batched.list.xi_y, "xi_y");
  expect_identical(one.list.xi_z, batched.list.xi_z, "xi_z");
  expect_identical(one.list.sliding, batched.list.sliding, "sliding");
  EXPECT_EQ(one.sums.contacts, batched.sums.contacts);
  EXPECT_EQ(one.sums.virial(0, 0), batched.sums.virial(0, 0));
  EXPECT_EQ(one.sums.dissipation, batched.sums.dissipation);
  EXPECT_EQ(one.sums.viscous_virial, batched.sums.viscous_virial);
}
void expect_same_evaluation(const System& s, bool budget) { expect_same_evaluation(s, budget, s.neighbor_list()); }

class BatchedLoop : public ::testing::TestWithParam<Variant> {};

}  // namespace

TEST_P(BatchedLoop, GivesTheOnePassLoopBitForBit) {
  const Variant& v = GetParam();
  ContactParams params;
  params.mu_s = params.mu_d = v.mu;
  params.k1_over_k = v.k1_over_k;
  params.kc_over_k = v.kc_over_k;
  params.adhesive_update = v.update;
  params.coulomb_normal = v.coulomb;
  params.tangential_arm = v.arm;
  const System s = worked_state(params, 1500);
  // The state exercises the law's cases: contacts, broken entries, and sliding ones.
  const NeighborList& list = s.neighbor_list();
  std::size_t sliding = 0;
  for (std::uint8_t state : list.sliding) sliding += state != 0;
  EXPECT_GT(s.last_sums().contacts, 1000u);
  EXPECT_LT(s.last_sums().contacts, list.j.size());  // entries apart, whose history is cleared
  if (params.frictional()) {
    EXPECT_GT(sliding, 10u);
  }
  expect_same_evaluation(s, true);
  expect_same_evaluation(s, false);
}

INSTANTIATE_TEST_SUITE_P(
    EveryLaw, BatchedLoop,
    ::testing::Values(Variant{"frictional_plastic_adhesive", 0.5, 0.5, 20.0},
                      Variant{"frictional_plastic", 0.5, 0.5, 0.0},
                      Variant{"frictional_elastic", 0.5, 1.0, 0.0},
                      Variant{"frictionless_plastic_adhesive", 0.0, 0.5, 5.0},
                      Variant{"frictionless_elastic", 0.0, 1.0, 0.0},
                      Variant{"mercury_update_luding_coulomb_radius_arm", 0.3, 0.5, 5.0,
                              AdhesiveUpdate::current_k2, CoulombNormal::repulsive,
                              TangentialArm::radius}),
    [](const ::testing::TestParamInfo<Variant>& p) { return std::string(p.param.name); });

// With threads each one runs the batched loop on its share of the rows: still the one-pass result.
TEST(BatchedLoopThreads, TwoThreadsGiveTheOnePassLoopBitForBit) {
  ContactParams params;
  params.kc_over_k = 5.0;
  const System s = worked_state(params, 3000);  // above kThreadedParticles
  const int saved = omp_get_max_threads();
  omp_set_num_threads(2);
  // the threaded loop (kThreadedParticles), or this tests nothing
  ASSERT_EQ(force_loop_threads(s.neighbor_list(), s.particles().size()), 2);
  expect_same_evaluation(s, true);
  omp_set_num_threads(saved);
}

// Large systems prefetch the neighbours' state in pass 1 (up to the list's last entries): the
// same forces and history, bit for bit. The path is forced on here: a system of
// kPrefetchParticles would take minutes under the sanitizers, and the path does not depend on N.
TEST(BatchedLoopPrefetch, PrefetchingGivesTheOnePassLoopBitForBit) {
  ContactParams params;
  params.kc_over_k = 5.0;
  const System s = worked_state(params, 3000);
  expect_same_evaluation(s, true, s.neighbor_list(), true);
  expect_same_evaluation(s, false, s.neighbor_list(), true);
  params.mu_s = params.mu_d = 0.0;  // frictionless: fewer arrays prefetched
  const System frictionless = worked_state(params, 3000);
  expect_same_evaluation(frictionless, true, frictionless.neighbor_list(), true);
}

// Pass 1 runs over the list's entries with each entry's row, derived once per list and kept in
// the workspace (EntryRows). A list edited by hand (one entry moved to the row before, the same
// number of entries) and marked changed must be derived again: a workspace that kept the old
// rows would put that entry's force on the wrong particle.
TEST(BatchedLoopEntryRows, AChangedListIsDerivedAgain) {
  ContactParams params;
  params.kc_over_k = 5.0;
  const System s = worked_state(params, 1500);
  ForceLoopOptions o;
  o.dt = s.dt();
  ForceWorkspace ws;
  Particles p = s.particles();
  NeighborList list = s.neighbor_list();
  compute_forces(p, list, s.box(), s.params(), o, ws);  // derives the rows of this list
  // The first entry of a row, in contact, moves to the row before (its neighbour is above both
  // rows): the row's start moves on by one.
  std::size_t row = 1;
  while (row < list.rows() && !(list.start[row] < list.start[row + 1] && list.delta_max[list.start[row]] > 0.0))
    ++row;
  ASSERT_LT(row, list.rows());
  ++list.start[row];
  list.mark_changed();
  Particles reused = s.particles(), fresh = s.particles();
  NeighborList reused_list = list, fresh_list = list;
  compute_forces(reused, reused_list, s.box(), s.params(), o, ws);
  o.one_pass = true;
  ForceWorkspace other;
  compute_forces(fresh, fresh_list, s.box(), s.params(), o, other);
  expect_identical(fresh.fx, reused.fx, "fx");
  expect_identical(fresh.fy, reused.fy, "fy");
  expect_identical(fresh.fz, reused.fz, "fz");
}

// Both updates of the history on the adhesive branch, reached on purpose: the worked states hold
// few adhesive contacts (none with the current-k2 update, whose moves the tests above therefore
// could not see). Each contact's history is set far above its overlap, so that it unloads past
// the adhesive limit at once and, for most, lands below delta_max*.
TEST(BatchedLoopAdhesiveBranch, BothUpdatesGiveTheOnePassLoopBitForBit) {
  for (const AdhesiveUpdate update : {AdhesiveUpdate::current_k2, AdhesiveUpdate::consistent_k2}) {
    ContactParams params;
    params.kc_over_k = 0.5;  // the adhesive limit reached from delta_max* at a third of it
    params.adhesive_update = update;
    const System s = worked_state(params, 1500);
    const Particles& p = s.particles();
    NeighborList list = s.neighbor_list();
    const LudingPairFactory pair_law(params);
    const double L = s.box().length;
    std::size_t adhesive = 0, below_star = 0;
    for (std::size_t i = 0; i < list.rows(); ++i)
      for (std::uint32_t k = list.start[i]; k < list.start[i + 1]; ++k) {
        const std::size_t j = list.j[k];
        const double dx = minimum_image(p.x[i] - p.x[j], L, 0.5 * L);
        const double dy = minimum_image(p.y[i] - p.y[j], L, 0.5 * L);
        const double dz = minimum_image(p.z[i] - p.z[j], L, 0.5 * L);
        const double delta = p.radius[i] + p.radius[j] - std::sqrt(dx * dx + dy * dy + dz * dz);
        if (!(delta > 0.0)) continue;
        const LudingPairLaw law = pair_law(p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]));
        list.delta_max[k] = std::min(law.delta_max_star, 30.0 * delta);
        double moved = list.delta_max[k];
        if (law.force(delta, moved) == -law.kc * delta) {
          ++adhesive;
          below_star += moved < law.delta_max_star;
        }
      }
    EXPECT_GT(adhesive, 150u);
    EXPECT_GT(below_star, 100u);
    expect_same_evaluation(s, true, list);
  }
}

// A row longer than a block (ContactBatch::kEntries): one big sphere, first in the numbering,
// touched by ~300 small ones. Its row runs through three blocks, and scatter carries its sums
// from one to the next: still the one-pass result, bit for bit.
TEST(BatchedLoopLongRow, ARowThroughSeveralBlocksGivesTheOnePassLoopBitForBit) {
  const std::size_t small = 400;
  const double L = 40.0, big_radius = 7.0, small_radius = 0.5;
  Particles p;
  p.resize(small + 1, true);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> gap(-0.1, 0.1);  // half overlapping, half apart within the skin
  p.x[0] = p.y[0] = p.z[0] = 0.5 * L;
  p.radius[0] = big_radius;
  for (std::size_t i = 1; i <= small; ++i) {
    double nx = gauss(rng), ny = gauss(rng), nz = gauss(rng);
    const double norm = std::sqrt(nx * nx + ny * ny + nz * nz);
    const double r = big_radius + small_radius + gap(rng);
    p.x[i] = 0.5 * L + r * nx / norm;
    p.y[i] = 0.5 * L + r * ny / norm;
    p.z[i] = 0.5 * L + r * nz / norm;
    p.radius[i] = small_radius;
  }
  for (std::size_t i = 0; i <= small; ++i) {
    p.vx[i] = 0.01 * gauss(rng);
    p.vy[i] = 0.01 * gauss(rng);
    p.vz[i] = 0.01 * gauss(rng);
    p.wx[i] = 0.01 * gauss(rng);
  }
  p.set_solid_spheres(2000.0);
  ContactParams params;
  params.mu_s = params.mu_d = 0.5;
  params.k1_over_k = 0.5;
  params.kc_over_k = 2.0;
  System s(std::move(p), L, params, 1e-4, 0.3);  // no spatial sort: the big sphere stays first
  for (int step = 0; step < 5; ++step) s.step();  // springs and plastic history
  const NeighborList& list = s.neighbor_list();
  ASSERT_GT(list.start[1] - list.start[0], 2 * ContactBatch::kEntries);  // the long row
  std::size_t big_contacts = 0;
  for (std::uint32_t k = list.start[0]; k < list.start[1]; ++k) big_contacts += list.delta_max[k] > 0.0;
  EXPECT_GT(big_contacts, ContactBatch::kEntries);  // in contact across more than one block
  expect_same_evaluation(s, true);
  expect_same_evaluation(s, false);
}
