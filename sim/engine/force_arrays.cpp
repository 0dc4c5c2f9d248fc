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

namespace {

MM_SIMD_CLONES void add_and_clear(double* f, double* part, std::int64_t begin, std::int64_t end) {
  double* __restrict out = f;
  double* __restrict in = part;
#pragma omp simd
  for (std::int64_t i = begin; i < end; ++i) {
    out[i] += in[i];
    in[i] = 0.0;
  }
}

}  // namespace

double reduce_thread_parts(double* f, const double* v, double gamma, double* const* parts, int count,
                           std::int64_t begin, std::int64_t end) {
  // One sweep per part: this thread's share of one component is a few tens of KB, in cache.
  const double v2 = start_with_drag(f, v, gamma, begin, end);
  for (int u = 0; u < count; ++u) add_and_clear(f, parts[u], begin, end);
  return v2;
}

}  // namespace mm::sim
