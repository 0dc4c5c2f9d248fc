// What a step on two OpenMP threads pays the machine beyond its work (docs/performance.md,
// nineteenth round): the step's synchronisation alone (until the twenty-third round the drift's
// parallel region, the force loop's region and its one barrier; SynchronisationOfAStep still
// times those), and the border's cache lines on top. In the force loop at
// N = 5000 the second thread's ~590 border particles fill ~75 lines in each of 15 arrays
// (positions, velocities, spins read by the first thread; forces and torques added to by both);
// the second thread writes them, the first reads them, every step. Run on 2 threads pinned
// (OMP_NUM_THREADS=2 OMP_PROC_BIND=true); the time is per step, both regions.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstddef>
#include <vector>

#include "sim/engine/team_barrier.hpp"

namespace {

constexpr int kArrays = 15;  // 9 read by the first thread, 6 added to by both (frictional law)

void SynchronisationOfAStep(benchmark::State& state) {
  for (auto _ : state) {
#pragma omp parallel
    { benchmark::ClobberMemory(); }
#pragma omp parallel
    {
#pragma omp barrier
    }
  }
  state.counters["threads"] = omp_get_max_threads();
}

// The same step, where thread 1 first writes `lines` lines of each array (its drift) and thread 0
// then reads them (its rows). Its time beyond Arg(0)'s, over lines_per_step, is the
// cost of a line moved from one core to the other and back, with many in flight.
void BorderLinesEachStep(benchmark::State& state) {
  const auto lines = static_cast<std::size_t>(state.range(0));
  std::vector<std::vector<double>> arrays(kArrays, std::vector<double>(8 * (lines + 1), 1.0));
  double sum = 0.0;
  for (auto _ : state) {
#pragma omp parallel
    {
      if (omp_get_thread_num() == omp_get_num_threads() - 1)
        for (auto& a : arrays)
          for (std::size_t l = 0; l < lines; ++l) a[8 * l] += 1.0;
    }
#pragma omp parallel reduction(+ : sum)
    {
#pragma omp barrier
      if (omp_get_thread_num() == 0)
        for (const auto& a : arrays)
          for (std::size_t l = 0; l < lines; ++l) sum += a[8 * l];
    }
  }
  benchmark::DoNotOptimize(sum);
  state.counters["lines_per_step"] = static_cast<double>(lines * kArrays);
}

// The pieces (twenty-third round): an empty libgomp region, a libgomp barrier, and TeamBarrier
// (team_barrier.hpp), the barrier the force loop meets since. libgomp's make a futex_wake system
// call each, ~1 us on these VMs; TeamBarrier spins on one line.
void EmptyRegion(benchmark::State& state) {
  for (auto _ : state) {
#pragma omp parallel
    { benchmark::ClobberMemory(); }
  }
}

constexpr int kBarriersPerIteration = 100;

void LibgompBarrier(benchmark::State& state) {
  for (auto _ : state) {
#pragma omp parallel
    for (int b = 0; b < kBarriersPerIteration; ++b) {
#pragma omp barrier
    }
  }
  state.counters["barriers"] = kBarriersPerIteration;
}

void SpinningTeamBarrier(benchmark::State& state) {
  mm::sim::TeamBarrier barrier;
  for (auto _ : state) {
#pragma omp parallel
    for (int b = 0; b < kBarriersPerIteration; ++b) barrier.wait(omp_get_num_threads());
  }
  state.counters["barriers"] = kBarriersPerIteration;
}

BENCHMARK(SynchronisationOfAStep)->UseRealTime();
BENCHMARK(EmptyRegion)->UseRealTime();
BENCHMARK(LibgompBarrier)->UseRealTime();
BENCHMARK(SpinningTeamBarrier)->UseRealTime();
BENCHMARK(BorderLinesEachStep)->Arg(0)->Arg(75)->Arg(150)->Arg(300)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
