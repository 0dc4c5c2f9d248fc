#include "sim/engine/cell_scan.hpp"

#include <immintrin.h>

#include "sim/engine/periodic_cube.hpp"
#include "sim/engine/simd_clones.hpp"

namespace mm::sim {

// Every member is written at out[m], and kept (m advances) only if it is a neighbour: no branch.
// Cloned: with AVX-512 or AVX2 the selects of the minimum image become masks and blends.
MM_SIMD_CLONES std::size_t scan_members_scalar(const ScanQuery& q, const BinnedMembers& b, std::uint32_t begin,
                                               std::uint32_t end, std::uint32_t* out, std::size_t m) {
  const double* __restrict bx = b.x;
  const double* __restrict by = b.y;
  const double* __restrict bz = b.z;
  const double* __restrict br = b.radius;
  const std::uint32_t* __restrict index = b.index;
  std::uint32_t* __restrict r = out;
  for (std::uint32_t k = begin; k < end; ++k) {
    const double ddx = minimum_image(q.x - bx[k], b.L, b.half);
    const double ddy = minimum_image(q.y - by[k], b.L, b.half);
    const double ddz = minimum_image(q.z - bz[k], b.L, b.half);
    const double cut = q.reach + br[k];
    const std::uint32_t c = index[k];
    r[m] = c;
    m += static_cast<std::size_t>((c > q.a) & (ddx * ddx + ddy * ddy + ddz * ddz < cut * cut));
  }
  return m;
}

namespace {

// minimum_image on 8 lanes, with the same two selects.
__attribute__((target("avx512f"))) inline __m512d minimum_image8(__m512d d, __m512d L, __m512d half,
                                                                 __m512d minus_half) {
  d = _mm512_mask_sub_pd(d, _mm512_cmp_pd_mask(d, half, _CMP_GT_OQ), d, L);
  return _mm512_mask_add_pd(d, _mm512_cmp_pd_mask(d, minus_half, _CMP_LT_OQ), d, L);
}

// What the AVX-512 scan broadcasts: the particle's position and reach, the box.
struct Broadcast {
  __m512d x, y, z, reach, L, half, minus_half;
  __m256i a;
};

__attribute__((target("avx512f,avx512vl"))) inline Broadcast broadcast(const ScanQuery& q, const BinnedMembers& b) {
  return {_mm512_set1_pd(q.x),   _mm512_set1_pd(q.y),      _mm512_set1_pd(q.z),
          _mm512_set1_pd(q.reach), _mm512_set1_pd(b.L),    _mm512_set1_pd(b.half),
          _mm512_set1_pd(-b.half), _mm256_set1_epi32(static_cast<int>(q.a))};
}

// Members 8 at a time; the last, partial group with masked loads (masked-off lanes read
// nothing). The same arithmetic as the scalar loop, in the same order, and no FMA: the same
// decisions. The kept indices are compacted in a register and stored whole (a compressing store
// to memory is slow on some AMD cores), so up to 7 lanes past the kept ones are written.
__attribute__((target("avx512f,avx512vl"), always_inline)) inline std::size_t scan8(
    const Broadcast& c, const BinnedMembers& b, std::uint32_t begin, std::uint32_t end, std::uint32_t* out,
    std::size_t m) {
  for (std::uint32_t k = begin; k < end; k += 8) {
    const std::uint32_t left = end - k;
    const __mmask8 lanes = left >= 8 ? __mmask8(0xff) : static_cast<__mmask8>((1u << left) - 1u);
    const __m512d dx =
        minimum_image8(_mm512_sub_pd(c.x, _mm512_maskz_loadu_pd(lanes, b.x + k)), c.L, c.half, c.minus_half);
    const __m512d dy =
        minimum_image8(_mm512_sub_pd(c.y, _mm512_maskz_loadu_pd(lanes, b.y + k)), c.L, c.half, c.minus_half);
    const __m512d dz =
        minimum_image8(_mm512_sub_pd(c.z, _mm512_maskz_loadu_pd(lanes, b.z + k)), c.L, c.half, c.minus_half);
    const __m512d cut = _mm512_add_pd(c.reach, _mm512_maskz_loadu_pd(lanes, b.radius + k));
    const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
    const __m256i index = _mm256_maskz_loadu_epi32(lanes, b.index + k);
    const __mmask8 keep = _mm512_mask_cmp_pd_mask(lanes, d2, _mm512_mul_pd(cut, cut), _CMP_LT_OQ) &
                          _mm256_cmpgt_epu32_mask(index, c.a);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + m), _mm256_maskz_compress_epi32(keep, index));
    m += static_cast<std::size_t>(__builtin_popcount(keep));
  }
  return m;
}

}  // namespace

__attribute__((target("avx512f,avx512vl"))) std::size_t scan_members_avx512(
    const ScanQuery& q, const BinnedMembers& b, std::uint32_t begin, std::uint32_t end, std::uint32_t* out,
    std::size_t m) {
  return scan8(broadcast(q, b), b, begin, end, out, m);
}

__attribute__((target("avx512f,avx512vl"))) std::size_t scan_ranges_avx512(
    const ScanQuery& q, const BinnedMembers& b, const MemberRange* ranges, int count, std::uint32_t* out,
    std::size_t m) {
  const Broadcast c = broadcast(q, b);
  for (int r = 0; r < count; ++r) m = scan8(c, b, ranges[r].begin, ranges[r].end, out, m);
  return m;
}

std::size_t scan_ranges_scalar(const ScanQuery& q, const BinnedMembers& b, const MemberRange* ranges, int count,
                               std::uint32_t* out, std::size_t m) {
  for (int r = 0; r < count; ++r) m = scan_members_scalar(q, b, ranges[r].begin, ranges[r].end, out, m);
  return m;
}

}  // namespace mm::sim
