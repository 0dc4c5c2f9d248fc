#pragma once
// Eight doubles at scattered indices into one AVX-512 register, by 8 scalar loads: ~3 x faster
// than vgatherdpd on these Zen 4 cores, from L1 and from memory (tests/benchmarks/bench_gather.cpp,
// docs/performance.md, thirteenth round). For code built with AVX-512 F (a target attribute).

#include <immintrin.h>

#include <cstdint>

namespace mm::sim {

__attribute__((target("avx512f"))) inline __m512d scattered_load8(const double* a, const std::uint32_t* index) {
  const __m128d a01 = _mm_loadh_pd(_mm_load_sd(a + index[0]), a + index[1]);
  const __m128d a23 = _mm_loadh_pd(_mm_load_sd(a + index[2]), a + index[3]);
  const __m128d a45 = _mm_loadh_pd(_mm_load_sd(a + index[4]), a + index[5]);
  const __m128d a67 = _mm_loadh_pd(_mm_load_sd(a + index[6]), a + index[7]);
  const __m256d low = _mm256_insertf128_pd(_mm256_castpd128_pd256(a01), a23, 1);
  const __m256d high = _mm256_insertf128_pd(_mm256_castpd128_pd256(a45), a67, 1);
  return _mm512_maskz_insertf64x4(0xff, _mm512_castpd256_pd512(low), high, 1);
}

}  // namespace mm::sim
