#include "sim/engine/contact_find.hpp"

#include <immintrin.h>

#include "sim/engine/periodic_cube.hpp"
#include "sim/engine/scattered_load.hpp"

namespace mm::sim {

namespace {

// The per-particle arrays pass 1 prefetches of a neighbour j for the later passes: read by
// pass 2, written by pass 3 (frictional scenes add the last three of each).
struct LaterPassArrays {
  const double* read[6];
  const double* written[6];
  explicit LaterPassArrays(const Particles& p)
      : read{p.vx.data(), p.vy.data(), p.vz.data(), p.wx.data(), p.wy.data(), p.wz.data()},
        written{p.fx.data(), p.fy.data(), p.fz.data(), p.tx.data(), p.ty.data(), p.tz.data()} {}
};

// Entry k's own prefetches: the position and radius of the neighbour kPrefetchAhead entries on
// (pass 1's), and what passes 2 and 3 read and write of this entry's neighbour j. Always
// inlined: as a function of its own GCC 12 finds it has no side effects (a prefetch has none)
// and deletes the calls, silently (it did here, and N = 2e5 ran 1.5 x slower).
template <bool Friction>
[[gnu::always_inline]] inline void prefetch_for_entry(const std::uint32_t* neighbour, std::uint32_t k, std::uint32_t j,
                                                      const double* x, const double* y, const double* z,
                                                      const double* radius, const LaterPassArrays& later) {
  const std::uint32_t next = neighbour[k + kPrefetchAhead];
  for (const double* a : {x, y, z, radius}) __builtin_prefetch(a + next);
  for (int a = 0; a < (Friction ? 6 : 3); ++a) __builtin_prefetch(later.read[a] + j);
  for (int a = 0; a < (Friction ? 6 : 3); ++a) __builtin_prefetch(later.written[a] + j, 1);
}

}  // namespace

// One flat loop over the entries, not rows and then their entries: rows hold ~5 entries, and a
// loop per row cost more than reading each entry's row (docs/performance.md, eighth round).
template <bool Friction, bool Plastic, bool Prefetch>
std::size_t find_contacts_scalar(const std::uint32_t* __restrict row_of, std::uint32_t e, std::uint32_t e_end,
                                 const Particles& p, const NeighborList& list, double L, double half,
                                 ContactBatch& __restrict b) {
  const LaterPassArrays later(p);
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict z = p.z.data();
  const double* __restrict radius = p.radius.data();
  const std::uint32_t* __restrict neighbour = list.j.data();
  const std::uint8_t* __restrict sliding = list.sliding.data();
  std::size_t n = 0;
  if constexpr (Friction || Plastic) {
    for (std::uint32_t g = 0; g < (e_end - e + 7) / 8; ++g) b.touching[g] = 0;
  }
  for (std::uint32_t k = e; k < e_end; ++k) {
    const std::uint32_t i = row_of[k], j = neighbour[k];
    if constexpr (Prefetch) prefetch_for_entry<Friction>(neighbour, k, j, x, y, z, radius, later);
    const double ai = radius[i];
    const double dx = minimum_image(x[i] - x[j], L, half);
    const double dy = minimum_image(y[i] - y[j], L, half);
    const double dz = minimum_image(z[i] - z[j], L, half);
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double aj = radius[j];
    const double rsum = ai + aj;
    // Written at slot n whatever the outcome; only a contact moves n on (no branch). What is
    // already in registers is stored: pass 2 would have to gather it element by element.
    b.i[n] = i;
    b.dx[n] = dx;
    b.dy[n] = dy;
    b.dz[n] = dz;
    b.ai[n] = ai;
    b.aj[n] = aj;
    b.j[n] = j;
    const bool touching = !(r2 >= rsum * rsum);  // NaN counts as touching, as in force_rows
    if constexpr (Friction || Plastic) {  // only a law with history needs the entry's index
      b.k[n] = k;
      b.touching[(k - e) / 8] |= static_cast<std::uint8_t>(touching << ((k - e) % 8));
    }
    if constexpr (Friction) b.sliding_before[n] = sliding[k];
    n += touching;
  }
  return n;
}

namespace {

#define MM_AVX512_FIND __attribute__((target("avx512f,avx512vl,avx512bw")))

// minimum_image on 8 lanes, with the same two selects.
MM_AVX512_FIND inline __m512d minimum_image8(__m512d d, __m512d L, __m512d half, __m512d minus_half) {
  d = _mm512_mask_sub_pd(d, _mm512_cmp_pd_mask(d, half, _CMP_GT_OQ), d, L);
  return _mm512_mask_add_pd(d, _mm512_cmp_pd_mask(d, minus_half, _CMP_LT_OQ), d, L);
}

// The lanes of `keep` packed to the front of a register and stored at out: only the kept lanes
// are written (a masked store; a compressing store to memory is slow on some AMD cores).
MM_AVX512_FIND inline void store_kept(double* out, __mmask8 keep, __mmask8 written, __m512d v) {
  _mm512_mask_storeu_pd(out, written, _mm512_maskz_compress_pd(keep, v));
}
MM_AVX512_FIND inline void store_kept(std::uint64_t* out, __mmask8 keep, __mmask8 written, __m512i v) {
  _mm512_mask_storeu_epi64(out, written, _mm512_maskz_compress_epi64(keep, v));
}

// Entries 8 at a time; the last, partial group with masked loads (the lanes past its end are
// computed on particle 0 and never kept). The same arithmetic as the scalar loop, in the same
// order, and no FMA: the same branch vectors and the same decisions.
template <bool Friction, bool Plastic, bool Prefetch>
MM_AVX512_FIND std::size_t avx512_find(const std::uint32_t* __restrict row_of, std::uint32_t e, std::uint32_t e_end,
                                       const Particles& p, const NeighborList& list, double L, double half,
                                       ContactBatch& __restrict b) {
  constexpr bool kHistory = Friction || Plastic;
  const LaterPassArrays later(p);
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict z = p.z.data();
  const double* __restrict radius = p.radius.data();
  const std::uint32_t* __restrict neighbour = list.j.data();
  const std::uint8_t* __restrict sliding = list.sliding.data();
  const std::size_t particles = p.size();
  const __m512d vL = _mm512_set1_pd(L), vhalf = _mm512_set1_pd(half), vminus_half = _mm512_set1_pd(-half);
  const __m512i lane = _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0);
  std::size_t n = 0;
  for (std::uint32_t k = e; k < e_end; k += 8) {
    const std::uint32_t left = e_end - k;
    const __mmask8 lanes = left >= 8 ? __mmask8(0xff) : static_cast<__mmask8>((1u << left) - 1u);
    const __m256i i = _mm256_maskz_loadu_epi32(lanes, row_of + k);
    const __m256i j = _mm256_maskz_loadu_epi32(lanes, neighbour + k);
    // The lanes' indices for scalar loads: the list's own, or in the last, partial group a copy
    // with particle 0 in the lanes past its end (read, never kept).
    alignas(32) std::uint32_t tail_i[8], tail_j[8];
    const std::uint32_t *is = row_of + k, *js = neighbour + k;
    if (left < 8) {
      _mm256_store_si256(reinterpret_cast<__m256i*>(tail_i), i);
      _mm256_store_si256(reinterpret_cast<__m256i*>(tail_j), j);
      is = tail_i, js = tail_j;
    }
    if constexpr (Prefetch) {
      for (std::uint32_t q = 0; q < 8 && q < left; ++q)
        prefetch_for_entry<Friction>(neighbour, k + q, js[q], x, y, z, radius, later);
    }
    // The rows of 8 entries (in order, as in every list) usually lie within 8 particles of the
    // first (rows hold ~5 entries): their values then come from one load and a permute each, not
    // 8 scalar loads each.
    const std::uint32_t first_row = row_of[k], last_row = row_of[k + (left >= 8 ? 7 : left - 1)];
    __m512d xi, yi, zi, ai;
    if (last_row - first_row < 8 && first_row + 8 <= particles) {
      const __m256i offset32 = _mm256_sub_epi32(i, _mm256_set1_epi32(static_cast<int>(first_row)));
      const __m512i offset = _mm512_maskz_cvtepu32_epi64(0xff, offset32);
      xi = _mm512_maskz_permutexvar_pd(0xff, offset, _mm512_loadu_pd(x + first_row));
      yi = _mm512_maskz_permutexvar_pd(0xff, offset, _mm512_loadu_pd(y + first_row));
      zi = _mm512_maskz_permutexvar_pd(0xff, offset, _mm512_loadu_pd(z + first_row));
      ai = _mm512_maskz_permutexvar_pd(0xff, offset, _mm512_loadu_pd(radius + first_row));
    } else {
      xi = scattered_load8(x, is);
      yi = scattered_load8(y, is);
      zi = scattered_load8(z, is);
      ai = scattered_load8(radius, is);
    }
    const __m512d aj = scattered_load8(radius, js);
    const __m512d dx = minimum_image8(_mm512_sub_pd(xi, scattered_load8(x, js)), vL, vhalf, vminus_half);
    const __m512d dy = minimum_image8(_mm512_sub_pd(yi, scattered_load8(y, js)), vL, vhalf, vminus_half);
    const __m512d dz = minimum_image8(_mm512_sub_pd(zi, scattered_load8(z, js)), vL, vhalf, vminus_half);
    const __m512d r2 =
        _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
    const __m512d rsum = _mm512_add_pd(ai, aj);
    // !(r2 >= rsum^2): NaN counts as touching, as in the scalar loop
    const __mmask8 touching = _mm512_mask_cmp_pd_mask(lanes, r2, _mm512_mul_pd(rsum, rsum), _CMP_NGE_UQ);
    if constexpr (kHistory) b.touching[(k - e) / 8] = touching;
    // No contact among the 8: nothing to store (most groups of a dilute state; in a dense one few,
    // so the branch is predictable at both ends).
    if (touching == 0) continue;
    const unsigned kept = static_cast<unsigned>(__builtin_popcount(touching));
    const __mmask8 written = static_cast<__mmask8>((1u << kept) - 1u);
    store_kept(b.i + n, touching, written, _mm512_maskz_cvtepu32_epi64(0xff, i));
    store_kept(b.j + n, touching, written, _mm512_maskz_cvtepu32_epi64(0xff, j));
    store_kept(b.dx + n, touching, written, dx);
    store_kept(b.dy + n, touching, written, dy);
    store_kept(b.dz + n, touching, written, dz);
    store_kept(b.ai + n, touching, written, ai);
    store_kept(b.aj + n, touching, written, aj);
    if constexpr (kHistory) {
      store_kept(b.k + n, touching, written, _mm512_add_epi64(_mm512_set1_epi64(k), lane));
    }
    if constexpr (Friction) {
      const __m128i state = _mm_maskz_loadu_epi8(lanes, sliding + k);
      store_kept(b.sliding_before + n, touching, written,
                 _mm512_maskz_cvtepi32_pd(0xff, _mm256_cvtepu8_epi32(state)));
    }
    n += kept;
  }
  return n;
}

}  // namespace

#undef MM_AVX512_FIND

// The AVX-512 loop is a function of its own: a template's target attribute must be on its first
// declaration, and the header's stays free of it.
template <bool Friction, bool Plastic, bool Prefetch>
std::size_t find_contacts_avx512(const std::uint32_t* row_of, std::uint32_t e, std::uint32_t e_end,
                                 const Particles& p, const NeighborList& list, double L, double half,
                                 ContactBatch& b) {
  return avx512_find<Friction, Plastic, Prefetch>(row_of, e, e_end, p, list, L, half, b);
}

#define MM_FIND_CONTACTS(F, P, A)                                                                               \
  template std::size_t find_contacts_scalar<F, P, A>(const std::uint32_t*, std::uint32_t, std::uint32_t,      \
                                                     const Particles&, const NeighborList&, double, double,    \
                                                     ContactBatch&);                                           \
  template std::size_t find_contacts_avx512<F, P, A>(const std::uint32_t*, std::uint32_t, std::uint32_t,      \
                                                     const Particles&, const NeighborList&, double, double,    \
                                                     ContactBatch&);
MM_FIND_CONTACTS(true, true, true)
MM_FIND_CONTACTS(true, true, false)
MM_FIND_CONTACTS(true, false, true)
MM_FIND_CONTACTS(true, false, false)
MM_FIND_CONTACTS(false, true, true)
MM_FIND_CONTACTS(false, true, false)
MM_FIND_CONTACTS(false, false, true)
MM_FIND_CONTACTS(false, false, false)
#undef MM_FIND_CONTACTS

}  // namespace mm::sim
