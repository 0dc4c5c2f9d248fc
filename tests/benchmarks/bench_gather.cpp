// How to read 8 doubles at scattered indices on this CPU: AVX-512 vgatherdpd against 8 scalar
// loads assembled in a register (what contact_find.cpp does), and against one load and a permute
// when the 8 indices lie in a window of 8 (the row particles' case). Sums 4 independent streams so
// that throughput, not latency, is measured. Spans: within L1 (512 doubles), L2 (20 000) and
// memory (2^20). docs/performance.md, thirteenth round: on Zen 4 the gather is ~3 x slower than
// the scalar loads. Skips where the CPU has no AVX-512.
#include <benchmark/benchmark.h>
#include <immintrin.h>

#include <cstdint>
#include <random>
#include <vector>

#include "sim/engine/cpu_avx512.hpp"
#include "sim/engine/scattered_load.hpp"

namespace {

enum class Read { gather, scalar_loads, load_permute };

__attribute__((target("avx512f"))) inline __m512d read8(const double* a, const std::uint32_t* index, Read how) {
  switch (how) {
    case Read::gather:
      return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xff,
                                      _mm256_loadu_si256(reinterpret_cast<const __m256i*>(index)), a, 8);
    case Read::scalar_loads:
      return mm::sim::scattered_load8(a, index);  // the engine's own
    case Read::load_permute: {  // the window starts at the first index, rounded down to 8
      const std::uint32_t first = index[0] & ~7u;
      const __m512i offset = _mm512_maskz_cvtepu32_epi64(
          0xff, _mm256_and_si256(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(index)), _mm256_set1_epi32(7)));
      return _mm512_maskz_permutexvar_pd(0xff, offset, _mm512_loadu_pd(a + first));
    }
  }
  return _mm512_setzero_pd();
}

__attribute__((target("avx512f"))) double sum_reads(const double* a, const std::uint32_t* index, std::size_t n,
                                                    Read how) {
  __m512d s0 = _mm512_setzero_pd(), s1 = s0, s2 = s0, s3 = s0;
  for (std::size_t k = 0; k + 32 <= n; k += 32) {
    s0 = _mm512_add_pd(s0, read8(a, index + k, how));
    s1 = _mm512_add_pd(s1, read8(a, index + k + 8, how));
    s2 = _mm512_add_pd(s2, read8(a, index + k + 16, how));
    s3 = _mm512_add_pd(s3, read8(a, index + k + 24, how));
  }
  alignas(64) double out[8];
  _mm512_store_pd(out, _mm512_add_pd(_mm512_add_pd(s0, s1), _mm512_add_pd(s2, s3)));
  return out[0] + out[7];
}

void BM_Read8(benchmark::State& state) {
  if (!mm::sim::cpu_avx512().f) {
    state.SkipWithError("this CPU has no AVX-512 F");
    return;
  }
  const auto how = static_cast<Read>(state.range(0));
  const std::size_t span = static_cast<std::size_t>(state.range(1)), n = 4096;
  std::vector<double> a(span + 8, 1.0);
  std::vector<std::uint32_t> index(n);
  std::mt19937 rng(1);
  std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(span - 1));
  for (auto& i : index) i = pick(rng);
  for (auto _ : state) benchmark::DoNotOptimize(sum_reads(a.data(), index.data(), n, how));
  state.counters["ns_per_8"] =
      benchmark::Counter(static_cast<double>(n / 8), benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

}  // namespace

// read: 0 gather, 1 scalar loads, 2 load and permute (a window of 8, any span)
BENCHMARK(BM_Read8)->ArgNames({"read", "span"})->ArgsProduct({{0, 1, 2}, {512, 20000, 1 << 20}});
BENCHMARK_MAIN();
