// Google Benchmark: the contact force loop alone (no integration, no neighbour build): the
// batched loop the engine runs on ordinary steps against the one-pass reference loop it runs on
// measuring steps, for each term of the law. Report medians: --benchmark_repetitions=5.
#include <benchmark/benchmark.h>

#include "sim/engine/contact_forces.hpp"
#include "sim/engine/initial_packing.hpp"
#include "sim/engine/system.hpp"

using namespace mm::sim;

namespace {

void BM_ContactForces(benchmark::State& state) {
  ParticleSpec spec;
  spec.count = state.range(0);
  spec.initial_volume_fraction = 0.45;  // random positions: about 3 contacts per particle
  ContactParams params;
  params.mu_s = params.mu_d = state.range(1) ? 0.5 : 0.0;
  params.k1_over_k = state.range(2) ? 0.666 : 1.0;
  params.kc_over_k = state.range(2) ? 1.0 : 0.0;
  InitialState init = random_packing(spec, params.frictional());
  System s(std::move(init.particles), init.box_length, params, 1e-6, 0.3, 1000);
  for (int i = 0; i < 5; ++i) s.step();  // sorted in space, with history in the list
  Particles p = s.particles();
  NeighborList list = s.neighbor_list();
  ForceWorkspace workspace;
  ForceLoopOptions o;
  o.dt = s.dt();
  o.energy_budget = state.range(3) != 0;
  o.one_pass = state.range(4) != 0;
  std::size_t contacts = 0;
  for (auto _ : state) {
    contacts = compute_forces(p, list, s.box(), params, o, workspace).contacts;
    benchmark::DoNotOptimize(p.fx.data());
  }
  const double c = static_cast<double>(contacts), entries = static_cast<double>(list.j.size());
  state.counters["contacts_per_particle"] = c / static_cast<double>(state.range(0));
  state.counters["entries_per_contact"] = entries / c;
  state.counters["per_contact"] = benchmark::Counter(static_cast<double>(state.iterations()) * c,
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_ContactForces)
    ->ArgNames({"N", "friction", "plastic", "budget", "one_pass"})
    // the four laws, batched, without and with the energy budget
    ->Args({5000, 0, 0, 0, 0})->Args({5000, 0, 1, 0, 0})->Args({5000, 1, 0, 0, 0})->Args({5000, 1, 1, 0, 0})
    ->Args({5000, 1, 1, 1, 0})
    // the one-pass reference loop
    ->Args({5000, 0, 0, 0, 1})->Args({5000, 1, 1, 0, 1})
    // a large system: neighbours and history from memory
    ->Args({200000, 1, 1, 0, 0})
    ->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
