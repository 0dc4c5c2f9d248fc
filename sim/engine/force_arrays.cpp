#include "sim/engine/force_arrays.hpp"

#include <algorithm>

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

MM_SIMD_CLONES void add_and_clear(double* f, double* part, std::int64_t begin, std::int64_t end) {
  double* __restrict out = f;
  double* __restrict in = part;
#pragma omp simd
  for (std::int64_t i = begin; i < end; ++i) {
    out[i] += in[i];
    in[i] = 0.0;
  }
}

std::uint32_t rows_reach(const std::uint32_t* start, const std::uint32_t* j, std::size_t row_begin,
                         std::size_t row_end) {
  std::uint32_t reach = static_cast<std::uint32_t>(row_end);
  const std::uint32_t* __restrict neighbour = j;
#pragma omp simd reduction(max : reach)
  for (std::uint32_t e = start[row_begin]; e < start[row_end]; ++e) reach = std::max(reach, neighbour[e] + 1);
  return reach;
}

}  // namespace mm::sim
