#include "sim/engine/history_write.hpp"

#include <immintrin.h>

namespace mm::sim {

template <bool Friction, bool Plastic>
void write_history_portable(std::uint32_t e, std::uint32_t e_end, const ContactBatch& b, NeighborList& list) {
  double* __restrict delta_max = list.delta_max.data();
  double* __restrict xi_x = list.xi_x.data();
  double* __restrict xi_y = list.xi_y.data();
  double* __restrict xi_z = list.xi_z.data();
  std::uint8_t* __restrict sliding = list.sliding.data();
  std::size_t q = 0;  // the next contact
  for (std::uint32_t k = e; k < e_end; ++k) {
    if ((b.touching[(k - e) / 8] >> ((k - e) % 8)) & 1u) {
      if constexpr (Plastic) delta_max[k] = b.delta_max[q];
      if constexpr (Friction) {
        sliding[k] = b.sliding[q] != 0.0;
        xi_x[k] = b.xi_x[q];
        xi_y[k] = b.xi_y[q];
        xi_z[k] = b.xi_z[q];
      }
      ++q;
    } else {  // out of contact: the history is forgotten
      if constexpr (Plastic) delta_max[k] = 0.0;
      if constexpr (Friction) {
        xi_x[k] = xi_y[k] = xi_z[k] = 0.0;
        sliding[k] = 0;
      }
    }
  }
}

namespace {

#define MM_AVX512_HISTORY __attribute__((target("avx512f,avx512vl,avx512bw")))

// The group's contacts' values from `from` into the touching lanes, zeros into the others, stored
// at the group's 8 entries (only the block's: `lanes`). The masked load reads only the group's
// contacts.
MM_AVX512_HISTORY inline void expand_store(double* to, const double* from, __mmask8 touching, __mmask8 contacts,
                                           __mmask8 lanes) {
  _mm512_mask_storeu_pd(to, lanes, _mm512_maskz_expand_pd(touching, _mm512_maskz_loadu_pd(contacts, from)));
}

template <bool Friction, bool Plastic>
MM_AVX512_HISTORY void avx512_write(std::uint32_t e, std::uint32_t e_end, const ContactBatch& b, NeighborList& list) {
  double* __restrict delta_max = list.delta_max.data();
  double* __restrict xi_x = list.xi_x.data();
  double* __restrict xi_y = list.xi_y.data();
  double* __restrict xi_z = list.xi_z.data();
  std::uint8_t* __restrict sliding = list.sliding.data();
  const __m512d zero = _mm512_setzero_pd();
  const __m128i one = _mm_set1_epi8(1);
  std::size_t q = 0;  // the group's first contact
  for (std::uint32_t k = e, g = 0; k < e_end; k += 8, ++g) {
    const std::uint32_t left = e_end - k;
    const __mmask8 lanes = left >= 8 ? __mmask8(0xff) : static_cast<__mmask8>((1u << left) - 1u);
    const __mmask8 touching = b.touching[g];
    const unsigned count = static_cast<unsigned>(__builtin_popcount(touching));
    const __mmask8 contacts = static_cast<__mmask8>((1u << count) - 1u);
    if constexpr (Plastic) expand_store(delta_max + k, b.delta_max + q, touching, contacts, lanes);
    if constexpr (Friction) {
      expand_store(xi_x + k, b.xi_x + q, touching, contacts, lanes);
      expand_store(xi_y + k, b.xi_y + q, touching, contacts, lanes);
      expand_store(xi_z + k, b.xi_z + q, touching, contacts, lanes);
      // sliding[k] = (the contact's state != 0), 0 out of contact
      const __m512d state = _mm512_maskz_expand_pd(touching, _mm512_maskz_loadu_pd(contacts, b.sliding + q));
      const __mmask8 slides = _mm512_cmp_pd_mask(state, zero, _CMP_NEQ_UQ);
      _mm_mask_storeu_epi8(sliding + k, lanes, _mm_maskz_mov_epi8(slides, one));
    }
    q += count;
  }
}

#undef MM_AVX512_HISTORY

}  // namespace

// A function of its own: a template's target attribute must be on its first declaration.
template <bool Friction, bool Plastic>
void write_history_avx512(std::uint32_t e, std::uint32_t e_end, const ContactBatch& b, NeighborList& list) {
  avx512_write<Friction, Plastic>(e, e_end, b, list);
}

#define MM_WRITE_HISTORY(F, P)                                                                            \
  template void write_history_portable<F, P>(std::uint32_t, std::uint32_t, const ContactBatch&, NeighborList&); \
  template void write_history_avx512<F, P>(std::uint32_t, std::uint32_t, const ContactBatch&, NeighborList&);
MM_WRITE_HISTORY(true, true)
MM_WRITE_HISTORY(true, false)
MM_WRITE_HISTORY(false, true)
#undef MM_WRITE_HISTORY

}  // namespace mm::sim
