// Google Benchmark: one step of the engine (force loop + integration) on random packings, for
// frictionless/frictional and elastic/plastic laws. Report medians: --benchmark_repetitions=5.
#include <benchmark/benchmark.h>

#include "sim/engine/initial_packing.hpp"
#include "sim/engine/system.hpp"

using namespace mm::sim;

namespace {
System make_system(std::int64_t n, double mu, double k1_over_k, bool sort) {
  ParticleSpec spec;
  spec.count = n;
  spec.initial_volume_fraction = 0.45;  // random positions: about 3 contacts per particle
  ContactParams params;
  params.mu_s = params.mu_d = mu;
  params.k1_over_k = k1_over_k;
  params.kc_over_k = 1.0;
  InitialState init = random_packing(spec, params.frictional());
  // dt far below the contact time: the state hardly moves however many iterations a size
  // needs, so every N is timed on the same kind of packing (about 3 contacts per particle).
  System s(std::move(init.particles), init.box_length, params, 1e-6, 0.3, sort ? 1000 : 0);
  for (int i = 0; i < 20; ++i) s.step();
  return s;
}

void BM_Step(benchmark::State& state) {
  const double mu = state.range(1) ? 0.5 : 0.0;
  const double k1 = state.range(2) ? 0.666 : 1.0;
  System s = make_system(state.range(0), mu, k1, state.range(3) != 0);
  for (auto _ : state) s.step();
  // seconds per particle-step (shown with an SI prefix, e.g. 150n = 150 ns)
  state.counters["contacts_per_particle"] =
      static_cast<double>(s.last_sums().contacts) / static_cast<double>(state.range(0));
  state.counters["per_particle_step"] = benchmark::Counter(
      static_cast<double>(state.iterations() * state.range(0)),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// The plain steps as `micromacro run` makes them between two that measure (System::steps: on
// threads in one parallel region), against as many calls of step() (a region each). On
// OMP_NUM_THREADS=2 the difference is what a region's start and end cost a step.
void BM_PlainSteps(benchmark::State& state) {
  constexpr std::int64_t kSteps = 16;
  const bool in_one_call = state.range(1) != 0;
  System s = make_system(state.range(0), 0.5, 0.666, true);
  for (auto _ : state) {
    if (in_one_call) {
      s.steps(kSteps);
    } else {
      for (std::int64_t k = 0; k < kSteps; ++k) s.step();
    }
  }
  state.counters["steps_in_regions"] = static_cast<double>(s.steps_in_team_regions());
  state.counters["per_particle_step"] = benchmark::Counter(
      static_cast<double>(state.iterations() * kSteps * state.range(0)),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
}  // namespace

// Real time: with threads the main thread's CPU time is not what a step costs.
BENCHMARK(BM_PlainSteps)
    ->ArgNames({"N", "in_one_call"})
    ->Args({5000, 0})->Args({5000, 1})->Args({20000, 0})->Args({20000, 1})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK(BM_Step)
    ->ArgNames({"N", "friction", "plastic", "sorted"})
    ->Args({5000, 0, 0, 1})->Args({5000, 0, 1, 1})->Args({5000, 1, 0, 1})->Args({5000, 1, 1, 1})
    // cost per particle-step against N (issue 7: flat within 25 % from 1e3 to 1e6)
    ->Args({1000, 1, 1, 1})->Args({20000, 1, 1, 1})->Args({50000, 1, 1, 1})->Args({200000, 1, 1, 1})
    ->Args({1000000, 1, 1, 1})
    // the same without the spatial sorting (particles in random order)
    ->Args({5000, 1, 1, 0})->Args({200000, 1, 1, 0})->Args({1000000, 1, 1, 0})
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
