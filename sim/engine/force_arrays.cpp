#include "sim/engine/force_arrays.hpp"

#include "sim/engine/simd_clones.hpp"

namespace mm::sim {

MM_SIMD_CLONES double start_with_drag(double* f, const double* v, double gamma, std::int64_t begin,
                                      std::int64_t end) {
  double* __restrict out = f;
  const double* __restrict in = v;
  double v2 = 0.0;
#pragma omp simd reduction(+ : v2)
  for (std::int64_t i = begin; i < end; ++i) {
    out[i] = -gamma * in[i];
    v2 += in[i] * in[i];
  }
  return v2;
}

}  // namespace mm::sim
