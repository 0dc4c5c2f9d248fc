#include "sim/engine/integrator_kernels.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "sim/engine/simd_clones.hpp"

namespace mm::sim {

IntegratorArrays::IntegratorArrays(Particles& p)
    : point(p.point_data()), motion(p.motion_data()), load(p.load_data()), inv_mass(p.inv_mass.data()),
      inv_inertia(p.inv_inertia.data()), rotation(p.has_rotation()) {}

namespace {

// Lanes is passed between always-inline helpers only, never across an ABI boundary.
#pragma GCC diagnostic ignored "-Wpsabi"

// Four lanes of a record: x, y, z and the padding (or the radius). GCC's vector extension, so
// that each clone gets its widest registers (AVX2 and AVX-512: one instruction per lane group).
typedef double Lanes __attribute__((vector_size(32)));
typedef long long LaneMask __attribute__((vector_size(32)));

[[gnu::always_inline]] inline Lanes load_lanes(const double* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
[[gnu::always_inline]] inline void store_lanes(double* p, Lanes v) { std::memcpy(p, &v, sizeof v); }
[[gnu::always_inline]] inline Lanes broadcast(double c) { return Lanes{c, c, c, c}; }

// Into [0, L) when the particle crossed one face; farther jumps are left for the fix-up. Two
// selects (c - L >= 0 after c >= L: the second never applies).
[[gnu::always_inline]] inline Lanes wrap_once(Lanes c, Lanes L) {
  c = c >= L ? c - L : c;
  return c < 0.0 ? c + L : c;
}
inline bool in_box(double c, double L) { return (c >= 0.0) & (c < L); }  // &: no branch
inline void wrap_far(double& c, double L) {
  if (!in_box(c, L)) c -= L * std::floor(c / L);
  if (c >= L) c = 0.0;  // c == L after round-off
}
[[gnu::always_inline]] inline Lanes minimum_image(Lanes d, Lanes L, Lanes half) {
  d = d > half ? d - L : d;
  return d < -half ? d + L : d;
}

// v += k f on one half of a Motion (4 lanes; the padding lane adds k 0).
[[gnu::always_inline]] inline void kick_lanes(double* v, const double* f, double k) {
  store_lanes(v, load_lanes(v) + broadcast(k) * load_lanes(f));
}

template <bool Rotation>
MM_SIMD_CLONES void half_kick(const IntegratorArrays& a, double h, std::int64_t begin, std::int64_t end) {
  double* __restrict motion = a.motion;
  const double* __restrict load = a.load;
  const double* __restrict inv_mass = a.inv_mass;
  const double* __restrict inv_inertia = a.inv_inertia;
  for (std::int64_t i = begin; i < end; ++i) {
    double* v = motion + kRecordStride * i;
    const double* f = load + kRecordStride * i;
    kick_lanes(v, f, h * inv_mass[i]);
    if constexpr (Rotation) kick_lanes(v + kRotationLane, f + kRotationLane, h * inv_inertia[i]);
  }
}

// The half kick, the deformation and the drift in one sweep. Returns bit 0: some particle moved
// too far; bit 1: some particle needs the far-jump fix-up (it is left out of bit 0: the fix-up
// pass checks it with its final position). No per-particle decision in the loop: its lanes only
// accumulate "outside the box" and "perhaps too far" (no horizontal sums); the exact test of the
// list, d^2 <= allowed^2, runs afterwards, and only if some particle came near the limit.
template <bool Rotation, bool Check>
MM_SIMD_CLONES unsigned kick_and_drift(const IntegratorArrays& a, const DriftStep& st,
                                       const NeighborList::DisplacementCheck& check, std::int64_t begin,
                                       std::int64_t end) {
  double* __restrict point = a.point;
  double* __restrict motion = a.motion;
  const double* __restrict load = a.load;
  const double* __restrict inv_mass = a.inv_mass;
  const double* __restrict inv_inertia = a.inv_inertia;
  const double* __restrict x_ref = check.x_ref;
  const double* __restrict y_ref = check.y_ref;
  const double* __restrict z_ref = check.z_ref;
  const double h = 0.5 * st.dt;
  // x s + v dt on x, y, z; on the radius lane r 1 + 0 0 = r, exactly (the padding lane of v is 0)
  const Lanes scale{st.scale, st.scale, st.scale, 1.0}, dt{st.dt, st.dt, st.dt, 0.0};
  const Lanes L = broadcast(st.L), zero = broadcast(0.0);
  const Lanes ref_L = broadcast(check.L), ref_half = broadcast(check.half);
  // |d| <= this on all three axes implies d^2 <= allowed^2 even after rounding (margin 1e-9)
  const double per_axis = std::sqrt(check.allowed2 / 3.0) * (1.0 - 1e-9);
  const Lanes near_axis{per_axis, per_axis, per_axis, std::numeric_limits<double>::infinity()};
  LaneMask outside{0, 0, 0, 0}, perhaps_far{0, 0, 0, 0};
  for (std::int64_t i = begin; i < end; ++i) {
    double* v = motion + kRecordStride * i;
    const double* f = load + kRecordStride * i;
    const Lanes vel = load_lanes(v) + broadcast(h * inv_mass[i]) * load_lanes(f);
    store_lanes(v, vel);
    if constexpr (Rotation) kick_lanes(v + kRotationLane, f + kRotationLane, h * inv_inertia[i]);
    double* x = point + kPointStride * i;
    const Lanes moved = wrap_once(load_lanes(x) * scale + vel * dt, L);
    store_lanes(x, moved);
    outside |= ~((moved >= zero) & (moved < L));  // also NaN; the radius lane is inside
    if constexpr (Check) {
      const Lanes ref{x_ref[i], y_ref[i], z_ref[i], 0.0};
      const Lanes d = minimum_image(moved - ref * ref_L, ref_L, ref_half);
      perhaps_far |= ~((d <= near_axis) & (d >= -near_axis));  // also NaN
    }
  }
  unsigned flags = (outside[0] | outside[1] | outside[2]) != 0 ? 2u : 0u;
  if (Check && (perhaps_far[0] | perhaps_far[1] | perhaps_far[2]) != 0)
    for (std::int64_t i = begin; i < end; ++i) {  // the exact test, as the list defines it
      const double* x = point + kPointStride * i;
      const bool inside = in_box(x[0], st.L) & in_box(x[1], st.L) & in_box(x[2], st.L);
      if (inside && check.too_far(static_cast<std::size_t>(i), x[0], x[1], x[2])) {
        flags |= 1u;
        break;
      }
    }
  return flags;
}

}  // namespace

void half_kick_particles(const IntegratorArrays& a, double dt, std::int64_t begin, std::int64_t end) {
  if (a.rotation) half_kick<true>(a, 0.5 * dt, begin, end);
  else half_kick<false>(a, 0.5 * dt, begin, end);
}

bool drift_particles(const IntegratorArrays& a, const DriftStep& step,
                     const NeighborList::DisplacementCheck* check, std::int64_t begin, std::int64_t end) {
  const NeighborList::DisplacementCheck none{};
  const unsigned flags =
      a.rotation ? (check ? kick_and_drift<true, true>(a, step, *check, begin, end)
                          : kick_and_drift<true, false>(a, step, none, begin, end))
                 : (check ? kick_and_drift<false, true>(a, step, *check, begin, end)
                          : kick_and_drift<false, false>(a, step, none, begin, end));
  bool far = flags & 1u;
  if (flags & 2u)  // a jump of more than one box length, or NaN: rare, scalar
    for (std::int64_t i = begin; i < end; ++i) {
      double* x = a.point + kPointStride * i;
      if (in_box(x[0], step.L) && in_box(x[1], step.L) && in_box(x[2], step.L)) continue;
      for (int c = 0; c < 3; ++c) wrap_far(x[c], step.L);
      if (check && check->too_far(static_cast<std::size_t>(i), x[0], x[1], x[2])) far = true;
    }
  return far;
}

}  // namespace mm::sim
