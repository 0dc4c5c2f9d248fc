#include "sim/engine/contact_inputs.hpp"

#include <immintrin.h>

#include "sim/engine/simd_clones.hpp"

namespace mm::sim {

template <bool Friction, bool Plastic>
MM_SIMD_CLONES void copy_contact_inputs_portable(std::size_t n, const ContactInputs& in, ContactBatch& b) {
  for (std::size_t q = 0; q < n; ++q) {
    const std::uint64_t i = b.i[q];
    b.tj_x[q] = in.vx[i];
    b.tj_y[q] = in.vy[i];
    b.tj_z[q] = in.vz[i];
    if constexpr (Friction) {
      b.ti_x[q] = in.wx[i];
      b.ti_y[q] = in.wy[i];
      b.ti_z[q] = in.wz[i];
    }
    const std::uint64_t k = b.k[q];
    if constexpr (Plastic) b.delta_max[q] = in.delta_max[k];
    if constexpr (Friction) {
      b.xi_x[q] = in.xi_x[k];
      b.xi_y[q] = in.xi_y[k];
      b.xi_z[q] = in.xi_z[k];
    }
  }
}

namespace {

#define MM_AVX512_INPUTS __attribute__((target("avx512f")))

// The 8 lanes' indices, and how to read arrays at them: from the window [first, first + 16) by two
// loads and a permute when every index is in it (unsigned: an index below first is not), else by
// 8 scalar loads (3 x faster than a vgatherdpd on Zen 4, contact_find.cpp).
struct InOrder {
  const std::uint64_t* index;
  __m512i offset;
  std::uint64_t first;
  bool window;
};

MM_AVX512_INPUTS inline InOrder in_order(const std::uint64_t* index, std::size_t limit) {
  InOrder r;
  r.index = index;
  r.first = index[0];
  r.offset = _mm512_sub_epi64(_mm512_load_si512(index), _mm512_set1_epi64(static_cast<long long>(r.first)));
  r.window = r.first + 16 <= limit && _mm512_cmpge_epu64_mask(r.offset, _mm512_set1_epi64(16)) == 0;
  return r;
}

MM_AVX512_INPUTS inline void copy8(const double* from, const InOrder& at, double* to) {
  if (at.window) {
    _mm512_store_pd(to, _mm512_permutex2var_pd(_mm512_loadu_pd(from + at.first), at.offset,
                                               _mm512_loadu_pd(from + at.first + 8)));
  } else {
    for (int lane = 0; lane < 8; ++lane) to[lane] = from[at.index[lane]];
  }
}

template <bool Friction, bool Plastic>
MM_AVX512_INPUTS void avx512_copy(std::size_t n, const ContactInputs& in, ContactBatch& b) {
  for (std::size_t q = 0; q < n; q += 8) {
    const InOrder i = in_order(b.i + q, in.particles);
    copy8(in.vx, i, b.tj_x + q);
    copy8(in.vy, i, b.tj_y + q);
    copy8(in.vz, i, b.tj_z + q);
    if constexpr (Friction) {
      copy8(in.wx, i, b.ti_x + q);
      copy8(in.wy, i, b.ti_y + q);
      copy8(in.wz, i, b.ti_z + q);
    }
    if constexpr (Friction || Plastic) {
      const InOrder k = in_order(b.k + q, in.entries);
      if constexpr (Plastic) copy8(in.delta_max, k, b.delta_max + q);
      if constexpr (Friction) {
        copy8(in.xi_x, k, b.xi_x + q);
        copy8(in.xi_y, k, b.xi_y + q);
        copy8(in.xi_z, k, b.xi_z + q);
      }
    }
  }
}

#undef MM_AVX512_INPUTS

}  // namespace

// A function of its own: a template's target attribute must be on its first declaration.
template <bool Friction, bool Plastic>
void copy_contact_inputs_avx512(std::size_t n, const ContactInputs& in, ContactBatch& b) {
  avx512_copy<Friction, Plastic>(n, in, b);
}

#define MM_COPY_CONTACT_INPUTS(F, P)                                                                        \
  template void copy_contact_inputs_portable<F, P>(std::size_t, const ContactInputs&, ContactBatch&); \
  template void copy_contact_inputs_avx512<F, P>(std::size_t, const ContactInputs&, ContactBatch&);
MM_COPY_CONTACT_INPUTS(true, true)
MM_COPY_CONTACT_INPUTS(true, false)
MM_COPY_CONTACT_INPUTS(false, true)
MM_COPY_CONTACT_INPUTS(false, false)
#undef MM_COPY_CONTACT_INPUTS

}  // namespace mm::sim
