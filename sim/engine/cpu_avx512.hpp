#pragma once
// Which AVX-512 subsets this CPU has, asked once per process. The loops written with AVX-512
// intrinsics (cell_scan, contact_find, contact_inputs, history_write) each say which they need.

namespace mm::sim {

struct Avx512Subsets {
  bool f, vl, bw;
};

inline const Avx512Subsets& cpu_avx512() {
  static const Avx512Subsets subsets{__builtin_cpu_supports("avx512f") != 0, __builtin_cpu_supports("avx512vl") != 0,
                                     __builtin_cpu_supports("avx512bw") != 0};
  return subsets;
}

}  // namespace mm::sim
