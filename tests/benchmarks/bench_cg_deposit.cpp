// Google Benchmark: the coarse-graining of one 5000-particle dense snapshot (issue 7: well under
// a second per frame on a 32^3 grid with w = <a>): the sources (particles and contact segments),
// the direct deposit, the FFT deposit (plan made once, as `micromacro cg` does per run), the
// fields formed from the sums, and the power (Voronoi) cells. Report medians:
// --benchmark_repetitions=5. tests/benchmarks/cg_accuracy.cpp gives the error of each path.
#include <benchmark/benchmark.h>

#include "../coarse/cg_test_packing.hpp"
#include "coarse/fields/cg_fields.hpp"
#include "coarse/fields/direct_deposit.hpp"
#include "coarse/fields/fft_deposit.hpp"
#include "coarse/voronoi/power_cells.hpp"

using namespace mm::coarse;

namespace {

const Snapshot& dense_snapshot() {  // nu = 0.73, radii 0.5-1.5, ~6 contacts per particle
  static const Snapshot s = test::random_packing(5000, 0.73, 5);
  return s;
}

const CgSources& dense_sources() {
  static const CgSources s = make_cg_sources(dense_snapshot());
  return s;
}

KernelType kernel_arg(std::int64_t a) {
  return a == 0 ? KernelType::lucy : a == 1 ? KernelType::gaussian : KernelType::heaviside;
}

GridSpec grid_arg(std::int64_t n) { return GridSpec::for_box(dense_snapshot().box, {int(n), int(n), int(n)}); }

void BM_CgSources(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(make_cg_sources(dense_snapshot()).segment.data());
}

// Args: kernel (0 Lucy, 1 Gaussian, 2 Heaviside), grid nodes per side; one thread, w = <a>
void BM_DepositDirect(benchmark::State& state) {
  const CgSources& src = dense_sources();
  const Kernel k = Kernel::with_width(kernel_arg(state.range(0)), src.mean_radius);
  const GridSpec g = grid_arg(state.range(1));
  DepositOptions o;
  o.threads = 1;
  for (auto _ : state) {
    FieldSums s(g);
    deposit_direct(k, src, s, o);
    benchmark::DoNotOptimize(s.data.data());
  }
}

void BM_DepositFft(benchmark::State& state) {
  const CgSources& src = dense_sources();
  const Kernel k = Kernel::with_width(kernel_arg(state.range(0)), src.mean_radius);
  const GridSpec g = grid_arg(state.range(1));
  FftConvolver convolver(g, false, 1);
  convolver.set_kernel(k);
  FftOptions o;
  o.threads = 1;
  for (auto _ : state) {
    FieldSums s(g);
    deposit_fft(src, s, convolver, o);
    benchmark::DoNotOptimize(s.data.data());
  }
}

void BM_FormFields(benchmark::State& state) {
  const CgSources& src = dense_sources();
  FieldSums sums(grid_arg(state.range(0)));
  DepositOptions o;
  o.threads = 1;
  deposit_direct(Kernel::with_width(KernelType::lucy, src.mean_radius), src, sums, o);
  for (auto _ : state) benchmark::DoNotOptimize(form_fields(sums));
}

void BM_PowerCells(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(compute_power_cells(dense_snapshot()).cell_volume.data());
}

}  // namespace

BENCHMARK(BM_CgSources)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DepositDirect)->ArgNames({"kernel", "n"})->ArgsProduct({{0, 1, 2}, {16, 32, 64}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DepositFft)->ArgNames({"kernel", "n"})->ArgsProduct({{0, 1, 2}, {16, 32, 64}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FormFields)->ArgNames({"n"})->Arg(32)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PowerCells)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
