#include "sim/engine/force_arrays.hpp"

#include <cstring>

#include "sim/engine/particles.hpp"
#include "sim/engine/simd_clones.hpp"

namespace mm::sim {

namespace {

typedef double Lanes __attribute__((vector_size(32)));  // one half of a record

template <bool Rotation>
MM_SIMD_CLONES double drag(double* load, const double* motion, double gamma, double gamma_r, std::int64_t begin,
                           std::int64_t end) {
  double* __restrict out = load;
  const double* __restrict in = motion;
  const Lanes g{-gamma, -gamma, -gamma, -gamma}, gr{-gamma_r, -gamma_r, -gamma_r, -gamma_r};
  Lanes v2{0.0, 0.0, 0.0, 0.0}, w2{0.0, 0.0, 0.0, 0.0};  // the padding lanes sum zeros
  for (std::int64_t i = begin; i < end; ++i) {
    Lanes v, f;
    std::memcpy(&v, in + kRecordStride * i, sizeof v);
    f = g * v;
    std::memcpy(out + kRecordStride * i, &f, sizeof f);
    v2 += v * v;
    if constexpr (Rotation) {
      std::memcpy(&v, in + kRecordStride * i + kRotationLane, sizeof v);
      f = gr * v;
      std::memcpy(out + kRecordStride * i + kRotationLane, &f, sizeof f);
      w2 += v * v;
    }
  }
  return gamma * (v2[0] + v2[1] + v2[2]) + (Rotation ? gamma_r * (w2[0] + w2[1] + w2[2]) : 0.0);
}

}  // namespace

double start_with_drag(double* load, const double* motion, double gamma, double gamma_r, bool rotation,
                       std::int64_t begin, std::int64_t end) {
  return rotation ? drag<true>(load, motion, gamma, gamma_r, begin, end)
                  : drag<false>(load, motion, gamma, gamma_r, begin, end);
}

}  // namespace mm::sim
