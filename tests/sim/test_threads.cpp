// OpenMP: the force loop split over threads gives the serial trajectory bit for bit.
#include <gtest/gtest.h>

#include <omp.h>

#include "sim/engine/contact_forces.hpp"
#include "sim/engine/initial_packing.hpp"
#include "sim/engine/system.hpp"

using namespace mm::sim;

namespace {
// A seeded random packing at nu = 0.6 (dense enough for the threaded force loop), on the
// calling thread count.
System packed_system(std::size_t count, std::uint64_t seed, const ContactParams& params, std::int64_t sort_every) {
  ParticleSpec spec;
  spec.count = count;
  spec.initial_volume_fraction = 0.6;
  spec.seed = seed;
  InitialState init = random_packing(spec, true);
  return System(std::move(init.particles), init.box_length, params, 0.0037, 0.3, sort_every);
}
}  // namespace

// Each particle's contributions are added in the order one thread adds them, so any thread count
// gives one thread's trajectory bit for bit (thread_split.hpp). 3 threads as well: the first
// thread's rows then reach past the second's particles into the third's.
TEST(Threads, AnyThreadCountGivesTheSerialTrajectoryBitForBit) {
  ContactParams params;  // Table 1: plastic, frictional
  params.kc_over_k = 5.0;
  constexpr int kCounts = 3;
  std::vector<double> x[kCounts], vx[kCounts], wz[kCounts], fx[kCounts], tz[kCounts];
  std::vector<std::uint32_t> counts[kCounts];
  std::vector<ContactRecord> records[kCounts];
  ContactPairs pairs[kCounts];
  double pressure[kCounts];
  std::int64_t sorts[kCounts];
  const int saved = omp_get_max_threads();
  for (int t = 0; t < kCounts; ++t) {
    omp_set_num_threads(t + 1);
    // 2500 particles, above the threading threshold; sorted every 40 steps: the numbering must
    // not depend on the thread count either
    System s = packed_system(2500, 11, params, 40);
    s.set_strain_rate(-1e-3);
    for (int step = 0; step < 150; ++step)  // measuring steps too, the last with the contacts
      s.step(step % 50 == 49, step == 149 ? &records[t] : nullptr, step == 149 ? &pairs[t] : nullptr);
    // dense enough for the threaded loop (kThreadedEntriesPerParticle), or this tests nothing
    ASSERT_EQ(force_loop_threads(s.neighbor_list(), s.particles().size()), t + 1);
    x[t] = s.particles().x;
    vx[t] = s.particles().vx;
    wz[t] = s.particles().wz;
    fx[t] = s.particles().fx;
    tz[t] = s.particles().tz;
    counts[t] = s.contact_counts();
    pressure[t] = s.last_sums().virial.trace();
    sorts[t] = s.spatial_sorts();
    // The cut followed the threads' measured speeds (ThreadSplit::balance): never exactly equal.
    if (t > 0) {
      EXPECT_NE(s.thread_split().share[0], 1.0 / (t + 1));
    }
  }
  omp_set_num_threads(saved);
  ASSERT_GT(sorts[0], 1);  // sorted again after the start, with a list to take the interface from
  ASSERT_GT(pairs[0].size(), 2500u);
  ASSERT_EQ(records[0].size(), pairs[0].size());
  for (std::size_t k = 0; k < pairs[0].size(); ++k) {  // the pairs are the records' particles
    ASSERT_EQ(pairs[0].i[k], records[0][k].i) << k;
    ASSERT_EQ(pairs[0].j[k], records[0][k].j) << k;
  }
  for (int t = 1; t < kCounts; ++t) {
    SCOPED_TRACE(t + 1);
    EXPECT_EQ(sorts[0], sorts[t]);
    EXPECT_EQ(x[0], x[t]);
    EXPECT_EQ(vx[0], vx[t]);
    EXPECT_EQ(wz[0], wz[t]);
    EXPECT_EQ(fx[0], fx[t]);
    EXPECT_EQ(tz[0], tz[t]);
    EXPECT_EQ(counts[0], counts[t]);
    EXPECT_EQ(pairs[0].i, pairs[t].i);
    EXPECT_EQ(pairs[0].j, pairs[t].j);
    EXPECT_NEAR(pressure[t] / pressure[0], 1.0, 1e-12);  // summed per thread: round-off
  }
}

// Where the threads' rows are cut (ThreadSplit::share) must not change the forces: a lopsided
// cut, for 2 and 3 threads, gives one thread's forces, torques and contact history bit for bit.
TEST(Threads, AnyCutOfTheRowsGivesTheSameForces) {
  ContactParams params;
  params.kc_over_k = 5.0;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  System s = packed_system(3000, 5, params, 50);
  s.set_strain_rate(-1e-3);
  for (int step = 0; step < 120; ++step) s.step();
  const auto evaluate = [&](int threads, const std::vector<double>& share) {
    omp_set_num_threads(threads);
    Particles p = s.particles();
    NeighborList list = s.neighbor_list();
    EXPECT_EQ(force_loop_threads(list, p.size()), threads);  // dense enough, or this tests nothing
    ForceLoopOptions o;
    o.dt = s.dt();
    ForceWorkspace ws;
    ws.split.share = share;  // kept by update(): the cut this test asks for
    compute_forces(p, list, s.box(), s.params(), o, ws);
    return std::make_pair(p, list);
  };
  const auto [p1, list1] = evaluate(1, {1.0});
  for (const std::vector<double>& share :
       {std::vector<double>{0.2, 0.8}, std::vector<double>{0.8, 0.2}, std::vector<double>{0.5, 0.15, 0.35}}) {
    SCOPED_TRACE(share.size());
    SCOPED_TRACE(share[0]);
    const auto [p, list] = evaluate(static_cast<int>(share.size()), share);
    EXPECT_EQ(p.fx, p1.fx);
    EXPECT_EQ(p.fz, p1.fz);
    EXPECT_EQ(p.tx, p1.tx);
    EXPECT_EQ(p.tz, p1.tz);
    EXPECT_EQ(list.delta_max, list1.delta_max);
    EXPECT_EQ(list.xi_y, list1.xi_y);
  }
  omp_set_num_threads(saved);
}

// The cut follows the speeds record() measured since the last list: half way from the last
// cut to shares in proportion to entries per second, kept within [0.5, 1.5] of an equal share.
TEST(Threads, TheCutMovesToTheMeasuredSpeedsAtTheNextList) {
  const System s = packed_system(3000, 5, ContactParams{}, 0);
  NeighborList list = s.neighbor_list();
  ThreadSplit split;
  split.update(list, 2);
  ASSERT_EQ(split.share, (std::vector<double>{0.5, 0.5}));
  const std::size_t equal_cut = split.rows_at[1];
  EXPECT_EQ(equal_cut, list.row_split(1, 2));
  // thread 1 twice as slow per entry; the same list: the cut holds
  split.record(0, 1e-3, 2000);
  split.record(1, 2e-3, 2000);
  split.update(list, 2);
  EXPECT_EQ(split.share[0], 0.5);
  // the next list: half way to 2/3 and 1/3
  list.build(s.particles(), s.box());
  split.update(list, 2);
  EXPECT_NEAR(split.share[0], 0.5 * (0.5 + 2.0 / 3.0), 1e-12);
  EXPECT_NEAR(split.share[1], 0.5 * (0.5 + 1.0 / 3.0), 1e-12);
  EXPECT_EQ(split.rows_at[1], first_row_at_share(list.start, split.share[0]));
  EXPECT_GT(split.rows_at[1], equal_cut);
  // the first runs follow the new cut: every particle of thread 0's rows is its own
  for (std::size_t i = 0; i < split.rows_at[1]; ++i) ASSERT_EQ(split.first[i], 0) << i;
  const std::vector<double> moved = split.share;
  // less than 1 ms measured: kept until there is more
  split.record(0, 0.25e-3, 1000);
  split.record(1, 0.25e-3, 3000);
  list.build(s.particles(), s.box());
  split.update(list, 2);
  EXPECT_EQ(split.share, moved);
  // a stalled thread is not starved: at most 1.5 x an equal share for the other
  split.record(0, 1e-3, 1000);
  split.record(1, 1.0, 1000);
  for (int k = 0; k < 6; ++k) {
    list.build(s.particles(), s.box());
    split.update(list, 2);
    split.record(0, 1e-3, 1000);
    split.record(1, 1.0, 1000);
  }
  EXPECT_NEAR(split.share[0], 0.75, 1e-12);
  EXPECT_NEAR(split.share[1], 0.25, 1e-12);
  // balance off: the cut stays where it is
  ThreadSplit fixed;
  fixed.balance = false;
  fixed.update(list, 2);
  fixed.record(0, 1e-3, 1000);
  fixed.record(1, 1e-1, 1000);
  list.build(s.particles(), s.box());
  fixed.update(list, 2);
  EXPECT_EQ(fixed.share, (std::vector<double>{0.5, 0.5}));
}

// With the balance off (`run --repeatable`) the cut stays equal, and a second run repeats the
// per-thread sums to the last bit; with it on, only the trajectory is promised bit for bit.
TEST(Threads, AFixedCutRepeatsThePressureToTheLastBit) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(2);
  double pressure[2];
  for (int run = 0; run < 2; ++run) {
    System s = packed_system(2500, 11, ContactParams{}, 40);
    s.set_thread_balance(false);
    s.set_strain_rate(-1e-3);
    for (int step = 0; step < 100; ++step) s.step(step == 99);
    ASSERT_EQ(force_loop_threads(s.neighbor_list(), s.particles().size()), 2);
    EXPECT_EQ(s.thread_split().share, (std::vector<double>{0.5, 0.5}));
    pressure[run] = s.last_sums().virial.trace();
  }
  omp_set_num_threads(saved);
  EXPECT_EQ(pressure[0], pressure[1]);
}
