// Google Benchmark: one rebuild of the neighbour list (cell binning, the cell scan, the contact
// history handed on to the new rows) on random packings the engine has sorted in space, as it
// rebuilds during a run. Report medians: --benchmark_repetitions=5.
#include <benchmark/benchmark.h>

#include "sim/engine/initial_packing.hpp"
#include "sim/engine/system.hpp"

using namespace mm::sim;

namespace {

void BM_NeighborBuild(benchmark::State& state) {
  ParticleSpec spec;
  spec.count = state.range(0);
  spec.initial_volume_fraction = static_cast<double>(state.range(1)) / 100.0;
  ContactParams params;  // Table 1: frictional, so the history carries springs
  InitialState init = random_packing(spec, params.frictional());
  // sorted in space (sort_every) and a few steps on, so that the list holds history to hand on
  System s(std::move(init.particles), init.box_length, params, 1e-6, 0.3, 1000);
  for (int i = 0; i < 5; ++i) s.step();
  const Particles& p = s.particles();
  NeighborList list = s.neighbor_list();
  for (auto _ : state) {
    list.build(p, s.box());
    benchmark::DoNotOptimize(list.j.data());
  }
  const double n = static_cast<double>(state.range(0));
  state.counters["entries_per_particle"] = static_cast<double>(list.j.size()) / n;
  state.counters["per_particle"] = benchmark::Counter(static_cast<double>(state.iterations()) * n,
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

// volume fraction in percent: 10 as the benchmark's dilute squeeze, 45 and 64 packed
BENCHMARK(BM_NeighborBuild)
    ->ArgNames({"N", "nu_percent"})
    ->Args({5000, 10})->Args({5000, 45})->Args({5000, 64})
    ->Args({100000, 45})->Args({100000, 64})
    ->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
