// OpenMP: the force loop split over threads gives the serial trajectory bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <omp.h>

#include "sim/engine/contact_forces.hpp"
#include "sim/engine/initial_packing.hpp"
#include "sim/engine/system.hpp"

using namespace mm::sim;

namespace {
// A seeded random packing at nu = 0.6 (above kThreadedParticles for the threaded force loop), on the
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
    // the threaded loop (kThreadedParticles), or this tests nothing
    ASSERT_EQ(force_loop_threads(s.neighbor_list(), s.particles().size()), t + 1);
    x[t] = s.particles().x;
    vx[t] = s.particles().vx;
    wz[t] = s.particles().wz;
    fx[t] = s.particles().fx;
    tz[t] = s.particles().tz;
    counts[t] = s.contact_counts();
    pressure[t] = s.last_sums().virial.trace();
    sorts[t] = s.spatial_sorts();
    // below kBalancedParticles the cut stays at equal shares (the balanced cut: the test below)
    if (t > 0) {
      EXPECT_EQ(s.thread_split().share[0], 1.0 / (t + 1));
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
    EXPECT_EQ(force_loop_threads(list, p.size()), threads);  // threaded, or this tests nothing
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

// compute_forces_steps, called directly (System::steps enters it on threads only): on one thread,
// forced or by the thread count, and on two, each evaluation is compute_forces' after what its
// `begin` changed, bit for bit, and the steps stop where `begin` or `end` says.
TEST(Threads, ComputeForcesStepsEvaluateAsComputeForcesAfterEachBegin) {
  ContactParams params;
  params.kc_over_k = 5.0;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  System s = packed_system(3000, 5, params, 0);
  s.set_strain_rate(-1e-3);
  for (int step = 0; step < 60; ++step) s.step();
  // Each step's own part: every particle moves by a few 1e-4 of a radius, so the contacts'
  // history goes on from evaluation to evaluation.
  const auto nudge = [](Particles& p, int evaluation) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.x[i] += 1e-4 * std::sin(0.37 * static_cast<double>(i) + evaluation);
      p.vz[i] += 1e-3 * std::cos(0.11 * static_cast<double>(i) - evaluation);
    }
  };
  struct Evaluated {
    std::vector<double> fx, tz, delta_max, xi_y;
    ForceSums sums;
  };
  const auto keep = [](const Particles& p, const NeighborList& list, const ForceSums& sums) {
    return Evaluated{p.fx, p.tz, list.delta_max, list.xi_y, sums};
  };
  constexpr int kEvaluations = 4;
  ForceLoopOptions o;
  o.dt = s.dt();
  std::vector<Evaluated> reference;
  {
    Particles p = s.particles();
    NeighborList list = s.neighbor_list();
    ForceWorkspace ws;
    for (int e = 0; e < kEvaluations; ++e) {
      nudge(p, e);
      const ForceSums sums = compute_forces(p, list, s.box(), s.params(), o, ws);
      reference.push_back(keep(p, list, sums));
    }
  }
  // stop_at: the evaluation whose `end` says stop (begin stops after kEvaluations)
  const auto run = [&](int threads, bool one_thread, int stop_at) {
    omp_set_num_threads(threads);
    Particles p = s.particles();
    NeighborList list = s.neighbor_list();
    EXPECT_EQ(force_loop_threads(list, p.size()), threads);  // the team this call asks for
    ForceWorkspace ws;
    ForceLoopOptions options = o;
    options.one_thread = one_thread;
    std::vector<Evaluated> made;
    int begun = 0;
    TeamSteps steps;
    steps.begin = [&] {
      if (begun == kEvaluations) return false;
      nudge(p, begun++);
      return true;
    };
    steps.end = [&](const ForceSums& sums) {
      made.push_back(keep(p, list, sums));
      return static_cast<int>(made.size()) != stop_at;
    };
    compute_forces_steps(p, list, s.box(), s.params(), options, ws, steps);
    EXPECT_EQ(begun, static_cast<int>(made.size()));  // no begin without its evaluation
    return made;
  };
  for (const auto& [threads, one_thread, stop_at] :
       {std::tuple{1, false, 0}, std::tuple{2, true, 0}, std::tuple{2, false, 0}, std::tuple{1, false, 3},
        std::tuple{2, false, 2}}) {
    SCOPED_TRACE(testing::Message() << threads << " threads, one_thread " << one_thread << ", end stops at "
                                    << stop_at);
    const std::vector<Evaluated> made = run(threads, one_thread, stop_at);
    ASSERT_EQ(made.size(), static_cast<std::size_t>(stop_at > 0 ? stop_at : kEvaluations));
    for (std::size_t e = 0; e < made.size(); ++e) {
      SCOPED_TRACE(e);
      EXPECT_EQ(made[e].fx, reference[e].fx);
      EXPECT_EQ(made[e].tz, reference[e].tz);
      EXPECT_EQ(made[e].delta_max, reference[e].delta_max);
      EXPECT_EQ(made[e].xi_y, reference[e].xi_y);
      EXPECT_EQ(made[e].sums.contacts, reference[e].sums.contacts);
      EXPECT_FALSE(made[e].sums.list_outdated);
      // summed per thread on two: round-off
      EXPECT_NEAR(made[e].sums.virial.trace() / reference[e].sums.virial.trace(), 1.0, 1e-12);
      EXPECT_NEAR(made[e].sums.dissipation / reference[e].sums.dissipation, 1.0, 1e-12);
      if (threads == 1 || one_thread) {
        EXPECT_EQ(made[e].sums.dissipation, reference[e].sums.dissipation);
      }
    }
  }
  // the history moved on between the evaluations, or the comparison above says little
  EXPECT_NE(reference[0].delta_max, reference[kEvaluations - 1].delta_max);
  EXPECT_NE(reference[0].fx, reference[1].fx);
  omp_set_num_threads(saved);
}

// The cut follows the speeds record() measured since the last list: half way from the last
// cut to shares in proportion to entries per second (by each thread's median evaluation), kept
// within [0.5, 1.5] of an equal share.
TEST(Threads, TheCutMovesToTheMeasuredSpeedsAtTheNextList) {
  const System s = packed_system(3000, 5, ContactParams{}, 0);
  NeighborList list = s.neighbor_list();
  ThreadSplit split;
  split.balance_from = 0;  // the rule itself, on a small list
  split.update(list, 2);
  ASSERT_EQ(split.share, (std::vector<double>{0.5, 0.5}));
  const std::size_t equal_cut = split.rows_at[1];
  EXPECT_EQ(equal_cut, list.row_split(1, 2));
  // `evaluations` force evaluations of `seconds` each, `entries` each, by thread t
  const auto measure = [](ThreadSplit& into, int t, double seconds, std::size_t entries, int evaluations) {
    for (int k = 0; k < evaluations; ++k) into.record(t, seconds, entries);
  };
  const auto next_list = [&](ThreadSplit& into) {
    list.build(s.particles(), s.box());
    into.update(list, 2);
  };
  // a cut for this list at equal shares, that balances whatever the particle count
  const auto equal_split = [&] {
    ThreadSplit fresh;
    fresh.balance_from = 0;
    fresh.update(list, 2);
    return fresh;
  };
  // thread 1 twice as slow per entry; the same list: the cut holds
  measure(split, 0, 0.1e-3, 2000, 10);
  measure(split, 1, 0.2e-3, 2000, 10);
  split.update(list, 2);
  EXPECT_EQ(split.share[0], 0.5);
  // the next list: half way to 2/3 and 1/3
  next_list(split);
  EXPECT_NEAR(split.share[0], 0.5 * (0.5 + 2.0 / 3.0), 1e-12);
  EXPECT_NEAR(split.share[1], 0.5 * (0.5 + 1.0 / 3.0), 1e-12);
  EXPECT_EQ(split.rows_at[1], first_row_at_share(list.start, split.share[0]));
  EXPECT_GT(split.rows_at[1], equal_cut);
  // the first runs follow the new cut: every particle of thread 0's rows is its own
  for (std::size_t i = 0; i < split.rows_at[1]; ++i) ASSERT_EQ(split.first[i], 0) << i;
  const std::vector<double> moved = split.share;
  // too little measured, in time (under 1 ms) or in evaluations (under 8): kept until there is more
  measure(split, 0, 0.02e-3, 1000, 10);
  measure(split, 1, 0.02e-3, 3000, 10);
  next_list(split);
  EXPECT_EQ(split.share, moved);
  ThreadSplit few = equal_split();
  measure(few, 0, 1e-3, 1000, 7);
  measure(few, 1, 2e-3, 1000, 7);
  next_list(few);
  EXPECT_EQ(few.share, (std::vector<double>{0.5, 0.5}));
  // Stalls are not slowness. After a cut moved to steady speeds, thread 1 as fast as thread 0 but
  // for 6 of its 12 evaluations, taken 20 x as long (another process on its CPU): neither the
  // mean nor the median would see that; the cut goes half way back to equal shares.
  ThreadSplit stalled = equal_split();
  measure(stalled, 0, 0.1e-3, 2000, 10);
  measure(stalled, 1, 0.2e-3, 2000, 10);
  next_list(stalled);
  const double steady = 0.5 * (0.5 + 2.0 / 3.0);
  ASSERT_NEAR(stalled.share[0], steady, 1e-12);
  measure(stalled, 0, 0.2e-3, 2000, 12);
  measure(stalled, 1, 0.2e-3, 2000, 6);
  measure(stalled, 1, 4e-3, 2000, 6);
  next_list(stalled);
  EXPECT_NEAR(stalled.share[0], 0.5 * (steady + 0.5), 1e-12);
  // a thread slow at every evaluation is slow: but not left without work, at most 1.5 x an
  // equal share for the other
  for (int k = 0; k < 6; ++k) {
    measure(split, 0, 1e-3, 1000, 10);
    measure(split, 1, 1.0, 1000, 10);
    next_list(split);
  }
  EXPECT_NEAR(split.share[0], 0.75, 1e-12);
  EXPECT_NEAR(split.share[1], 0.25, 1e-12);
  // balance off: the cut stays where it is
  ThreadSplit fixed = equal_split();
  fixed.balance = false;
  measure(fixed, 0, 1e-3, 1000, 10);
  measure(fixed, 1, 1e-1, 1000, 10);
  next_list(fixed);
  EXPECT_EQ(fixed.share, (std::vector<double>{0.5, 0.5}));
}

namespace {
// Drives a fresh packing (count particles, cohesive, sorted every 40 steps, compressed) on one
// thread and on two, and expects the same positions and spins, bit for bit.
void expect_the_serial_trajectory_on_two_threads(std::size_t count, std::uint64_t seed,
                                                 const std::function<void(System&, int threads)>& drive) {
  ContactParams params;
  params.kc_over_k = 5.0;
  const int saved = omp_get_max_threads();
  std::vector<double> x[2], wz[2];
  for (int t = 0; t < 2; ++t) {
    omp_set_num_threads(t + 1);
    System s = packed_system(count, seed, params, 40);
    s.set_strain_rate(-1e-3);
    drive(s, t + 1);
    EXPECT_EQ(force_loop_threads(s.neighbor_list(), s.particles().size()), t + 1);
    x[t] = s.particles().x;
    wz[t] = s.particles().wz;
  }
  omp_set_num_threads(saved);
  EXPECT_EQ(x[0], x[1]);
  EXPECT_EQ(wz[0], wz[1]);
}
}  // namespace

// A cut that moves during a run (as ThreadSplit::balance moves it, from kBalancedParticles)
// still gives one thread's trajectory bit for bit. The cut is set by hand half way through, so
// that the test does not depend on the timings.
TEST(Threads, ACutMovedDuringTheRunGivesTheSerialTrajectoryBitForBit) {
  expect_the_serial_trajectory_on_two_threads(kBalancedParticles, 17, [](System& s, int threads) {
    s.set_adaptive_threads(false);  // every step on the threads, the cut at the shares set here
    for (int step = 0; step < 40; ++step) s.step();
    s.thread_split().share = {0.62, 0.38};
    for (int step = 0; step < 40; ++step) s.step();
    if (threads == 2) {  // the new cut took effect at a list built after it was set
      EXPECT_EQ(s.thread_split().rows_at[1], first_row_at_share(s.neighbor_list().start, 0.62));
    }
  });
}

namespace {
// How a run ended: its trajectory (compared bit for bit) and its energies (at round-off).
struct RunEnd {
  std::vector<double> x, vx, wz;
  double dissipated, work, pressure;
  std::size_t builds;
  std::int64_t steps, in_regions;
  explicit RunEnd(const System& s)
      : x(s.particles().x), vx(s.particles().vx), wz(s.particles().wz), dissipated(s.dissipated_energy()),
        work(s.deformation_work()), pressure(s.last_sums().virial.trace()), builds(s.neighbor_list().builds()),
        steps(s.step_count()), in_regions(s.steps_in_team_regions()) {}
};

// Table 1 with kc/k = 5, 2500 particles compressing, every step on the threads: on one thread
// and on two, with the steps `drive` makes.
std::vector<RunEnd> on_one_and_two_threads(std::uint64_t seed, const std::function<void(System&, int threads)>& drive) {
  ContactParams params;  // background damping on velocities and spins
  params.kc_over_k = 5.0;
  const int saved = omp_get_max_threads();
  std::vector<RunEnd> ends;
  for (int t = 0; t < 2; ++t) {
    omp_set_num_threads(t + 1);
    System s = packed_system(2500, seed, params, 40);
    s.set_adaptive_threads(false);  // every step on the threads: each rebuild after the first is the drift's
    s.set_strain_rate(-1e-3);
    drive(s, t + 1);
    EXPECT_EQ(force_loop_threads(s.neighbor_list(), s.particles().size()), t + 1);
    ends.emplace_back(s);
  }
  omp_set_num_threads(saved);
  return ends;
}

void expect_the_same_run(const RunEnd& one, const RunEnd& two) {
  EXPECT_GT(one.builds, 5u);  // the drift found the list outdated, and the loop stopped, often
  EXPECT_EQ(one.builds, two.builds);
  EXPECT_EQ(one.steps, two.steps);
  EXPECT_EQ(one.x, two.x);
  EXPECT_EQ(one.vx, two.vx);
  EXPECT_EQ(one.wz, two.wz);
  ASSERT_GT(one.dissipated, 0.0);
  EXPECT_NEAR(two.dissipated / one.dissipated, 1.0, 1e-12);
  EXPECT_NEAR(two.work / one.work, 1.0, 1e-12);
  EXPECT_NEAR(two.pressure / one.pressure, 1.0, 1e-12);
}
}  // namespace

// On threads the step's drift runs in the force loop's region (DriftFirst); when it moves a
// particle beyond the skin the loop stops, the list is rebuilt and the forces evaluated again.
// Both give one thread's trajectory bit for bit, and the energy sums (the drag's from the
// drift's per-thread sums) at round-off.
TEST(Threads, TheDriftInTheForceLoopGivesTheSerialTrajectoryAndEnergies) {
  const std::vector<RunEnd> ends = on_one_and_two_threads(31, [](System& s, int) {
    for (int step = 0; step < 200; ++step) s.step(step % 50 == 49);
  });
  expect_the_same_run(ends[0], ends[1]);
}

// When OpenMP gives the force loop fewer threads than its split was made for (here: steps run
// by one thread of an active parallel region, where a nested one gets a team of one), the one thread it
// has drifts every particle and adds every contact: one thread's trajectory and energies.
TEST(Threads, ATeamSmallerThanTheSplitStillDriftsAndAddsEverything) {
  ContactParams params;
  params.kc_over_k = 5.0;
  const int saved = omp_get_max_threads();
  std::vector<double> x[2], vx[2];
  double dissipated[2];
  std::size_t builds[2];
  for (int run = 0; run < 2; ++run) {
    omp_set_num_threads(run == 0 ? 1 : 2);
    System s = packed_system(2500, 37, params, 40);
    s.set_adaptive_threads(false);
    s.set_strain_rate(-1e-3);
    if (run == 0) {
      for (int step = 0; step < 120; ++step) s.step();
    } else {
      int inner_team = 0;
      const int levels = omp_get_max_active_levels();
      omp_set_max_active_levels(1);  // a region inside an active one gets one thread
#pragma omp parallel num_threads(2)
      if (omp_get_thread_num() == 0) {
        omp_set_num_threads(2);  // what the nested regions ask for
        EXPECT_EQ(force_loop_threads(s.neighbor_list(), s.particles().size()), 2);
#pragma omp parallel num_threads(2)
        inner_team = omp_get_num_threads();
        for (int step = 0; step < 120; ++step) s.step();
      }
      omp_set_max_active_levels(levels);
      EXPECT_EQ(inner_team, 1);
    }
    x[run] = s.particles().x;
    vx[run] = s.particles().vx;
    dissipated[run] = s.dissipated_energy();
    builds[run] = s.neighbor_list().builds();
  }
  omp_set_num_threads(saved);
  EXPECT_GT(builds[0], 3u);
  EXPECT_EQ(builds[0], builds[1]);
  EXPECT_EQ(x[0], x[1]);
  EXPECT_EQ(vx[0], vx[1]);
  EXPECT_NEAR(dissipated[1] / dissipated[0], 1.0, 1e-12);
}

// System::steps runs plain steps in one parallel region (TeamSteps), the step's bookkeeping on
// thread 0 between two barriers: one thread's step() trajectory bit for bit, through the
// rebuilds the drift triggers (each ends a region; the next step starts another), and its
// energies at round-off. It fails if a step of the region skips its drift's drag energy or
// its deformation work.
TEST(Threads, StepsInOneRegionGiveTheSerialTrajectoryAndEnergies) {
  const std::vector<RunEnd> ends = on_one_and_two_threads(41, [](System& s, int threads) {
    for (int block = 0; block < 4; ++block) {
      if (threads == 1) {
        for (int step = 0; step < 49; ++step) s.step();
      } else {
        s.steps(49);
      }
      s.step(true);
    }
  });
  EXPECT_EQ(ends[0].in_regions, 0);
  // more than half of the 196 plain steps: a step whose drift goes too far ends its region
  EXPECT_GT(ends[1].in_regions, 98) << ends[1].builds << " builds";
  expect_the_same_run(ends[0], ends[1]);
}

// With ThreadChoice's trials the thread count changes from window to window: a step it gives
// one thread ends the region and runs as step() does. One thread's trajectory still.
TEST(Threads, StepsInRegionsFollowTheTrialsOfTheThreadCount) {
  std::int64_t in_regions = 0;
  expect_the_serial_trajectory_on_two_threads(2500, 43, [&](System& s, int threads) {
    for (int block = 0; block < 4; ++block) {
      s.steps(99);
      s.step(true);
    }
    if (threads == 2) {
      in_regions = s.steps_in_team_regions();
      EXPECT_GT(s.thread_choice().steps_on_one(), 0);  // a trial's window on one thread came
    }
  });
  EXPECT_GT(in_regions, 0);
}

// steps() where OpenMP gives a team of one (inside an active region): that thread drifts every
// particle and adds every contact, step after step, as step() on one thread.
TEST(Threads, StepsInATeamSmallerThanTheSplitStillMakeTheSerialTrajectory) {
  const int saved = omp_get_max_threads();
  std::vector<double> x[2], vx[2];
  for (int run = 0; run < 2; ++run) {
    omp_set_num_threads(run == 0 ? 1 : 2);
    System s = packed_system(2500, 47, ContactParams{}, 40);
    s.set_adaptive_threads(false);
    s.set_strain_rate(-1e-3);
    if (run == 0) {
      for (int step = 0; step < 120; ++step) s.step();
    } else {
      s.step();  // on the threads: steps() then opens its region
      const int levels = omp_get_max_active_levels();
      omp_set_max_active_levels(1);
#pragma omp parallel num_threads(2)
      if (omp_get_thread_num() == 0) {
        omp_set_num_threads(2);
        s.steps(119);
      }
      omp_set_max_active_levels(levels);
      EXPECT_GT(s.steps_in_team_regions(), 50);
    }
    x[run] = s.particles().x;
    vx[run] = s.particles().vx;
  }
  omp_set_num_threads(saved);
  EXPECT_EQ(x[0], x[1]);
  EXPECT_EQ(vx[0], vx[1]);
}

// A box that would shrink below 2 (a_i + a_j) in a step of the region: the error leaves
// steps() (not std::terminate, as an exception out of a parallel region would), and the state is
// the last good one.
TEST(Threads, ABoxTooSmallInARegionIsReportedAndTheStateKept) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(2);
  System s = packed_system(2500, 53, ContactParams{}, 40);
  s.set_adaptive_threads(false);
  for (int step = 0; step < 5; ++step) s.step();
  s.steps(20);
  ASSERT_GT(s.steps_in_team_regions(), 0);
  const std::int64_t before = s.step_count();
  const double length = s.box().length;
  s.set_strain_rate(std::log(0.1) / s.dt());  // the next step's box: a tenth of this one
  try {
    s.steps(10);
    ADD_FAILURE() << "a box of length " << s.box().length << " was simulated";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("minimum image"), std::string::npos) << e.what();
  }
  omp_set_num_threads(saved);
  EXPECT_EQ(s.step_count(), before);
  EXPECT_EQ(s.box().length, length);
}

// With the balance off (`run --repeatable`) the cut stays equal, and a second run repeats the
// per-thread sums to the last bit; with it on, only the trajectory is promised bit for bit. At
// kBalancedParticles, where the balance would otherwise move the cut.
TEST(Threads, AFixedCutRepeatsThePressureToTheLastBit) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(2);
  double pressure[2];
  for (int run = 0; run < 2; ++run) {
    System s = packed_system(kBalancedParticles, 11, ContactParams{}, 40);
    s.set_adaptive_threads(false);
    s.set_strain_rate(-1e-3);
    for (int step = 0; step < 100; ++step) s.step(step == 99);
    ASSERT_EQ(force_loop_threads(s.neighbor_list(), s.particles().size()), 2);
    EXPECT_EQ(s.thread_split().share, (std::vector<double>{0.5, 0.5}));
    pressure[run] = s.last_sums().virial.trace();
  }
  omp_set_num_threads(saved);
  EXPECT_EQ(pressure[0], pressure[1]);
}

// The thread count that changes from step to step (ThreadChoice's trials alternate the threads and
// one thread in windows; it then settles on either) gives one thread's trajectory bit for bit.
TEST(Threads, ATrialOfTheThreadCountGivesTheSerialTrajectoryBitForBit) {
  expect_the_serial_trajectory_on_two_threads(2500, 23, [](System& s, int threads) {
    // The first trial comes after ThreadChoice::kSettleSteps, or at the renumbering that packs
    // the threads' border, and starts with a window on one thread: the count changes both ways
    // within these steps whatever the timings (a window lasts 20 ms or 16 timed steps).
    int to_one = 0, to_threads = 0;
    bool last_on_one = false;
    for (int step = 0; step < 400; ++step) {
      const std::int64_t on_one = s.thread_choice().steps_on_one();
      s.step(step % 100 == 99);
      const bool ran_on_one = s.thread_choice().steps_on_one() > on_one;
      if (step > 0 && ran_on_one != last_on_one) ++(ran_on_one ? to_one : to_threads);
      last_on_one = ran_on_one;
    }
    if (threads == 2) {
      EXPECT_GE(to_one, 1);
      EXPECT_GE(to_threads, 1);
    }
  });
}

namespace {
// Of the particles in the upper half of the rows (by entries) that the lower half's rows read,
// the fraction that sits among the upper half's first 1.25 x their number: ~1 when the
// numbering packs the border (interface_first), ~their share of the rows when it does not.
double packed_border_fraction(const NeighborList& list) {
  const std::size_t cut = first_row_at_share(list.start, 0.5);
  std::vector<bool> border(list.rows(), false);
  std::size_t count = 0;
  for (std::size_t i = 0; i < cut; ++i)
    for (std::uint32_t k = list.start[i]; k < list.start[i + 1]; ++k)
      if (list.j[k] >= cut && !border[list.j[k]]) {
        border[list.j[k]] = true;
        ++count;
      }
  const std::size_t front = cut + count + count / 4;
  std::size_t in_front = 0;
  for (std::size_t i = cut; i < std::min(front, list.rows()); ++i) in_front += border[i];
  return count == 0 ? 0.0 : static_cast<double>(in_front) / static_cast<double>(count);
}
}  // namespace

// A state for threads is renumbered with the threads' border packed at its first
// neighbour rebuild, not sort_every steps later: a run that starts dense has the border in few
// lines from then on.
TEST(Threads, ADenseStateGetsItsBorderPackedAtTheFirstRebuild) {
  System s = packed_system(3000, 29, ContactParams{}, 1000);
  ASSERT_TRUE(force_loop_threadable(s.neighbor_list(), s.particles().size()));
  EXPECT_EQ(s.spatial_sorts(), 1);  // the constructor's, before any list: the spatial order only
  const double before = packed_border_fraction(s.neighbor_list());
  s.set_strain_rate(-1e-3);
  const std::size_t builds = s.neighbor_list().builds();
  int steps = 0;
  while (s.neighbor_list().builds() == builds && steps < 500) {
    s.step();
    ++steps;
  }
  ASSERT_LT(steps, 500);
  EXPECT_EQ(s.spatial_sorts(), 2);
  const double after = packed_border_fraction(s.neighbor_list());
  EXPECT_GT(after, 0.9);
  EXPECT_LT(before, 0.6);
  // and not again until sort_every steps later
  for (int k = 0; k < 200; ++k) s.step();
  EXPECT_EQ(s.spatial_sorts(), 2);
}
