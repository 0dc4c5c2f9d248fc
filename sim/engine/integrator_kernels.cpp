#include "sim/engine/integrator_kernels.hpp"

#include <cmath>

#include "sim/engine/simd_clones.hpp"

namespace mm::sim {

IntegratorArrays::IntegratorArrays(Particles& p)
    : x(p.x.data()), y(p.y.data()), z(p.z.data()), vx(p.vx.data()), vy(p.vy.data()), vz(p.vz.data()),
      wx(p.wx.data()), wy(p.wy.data()), wz(p.wz.data()), fx(p.fx.data()), fy(p.fy.data()),
      fz(p.fz.data()), tx(p.tx.data()), ty(p.ty.data()), tz(p.tz.data()), inv_mass(p.inv_mass.data()),
      inv_inertia(p.inv_inertia.data()), rotation(p.has_rotation()) {}

namespace {

// Into [0, L) when the particle crossed one face; farther jumps are left for the fix-up. Two
// selects (c - L >= 0 after c >= L: the second never applies), so the loop vectorises.
inline double wrap_once(double c, double L) {
  c = c >= L ? c - L : c;
  return c < 0.0 ? c + L : c;
}
inline bool in_box(double c, double L) { return (c >= 0.0) & (c < L); }  // &: no branch
inline void wrap_far(double& c, double L) {
  if (!in_box(c, L)) c -= L * std::floor(c / L);
  if (c >= L) c = 0.0;  // c == L after round-off
}

// One component's half kick, v += k f; with Closing the step's deferred one first, in the
// arithmetic of a pass of its own: (v + k f) + k f.
template <bool Closing>
inline void kick(double& v, double k, double f) {
  if constexpr (Closing) v += k * f;
  v += k * f;
}

template <bool Rotation>
MM_SIMD_CLONES void half_kick(const IntegratorArrays& a, double h, std::int64_t begin, std::int64_t end) {
  double* __restrict vx = a.vx;
  double* __restrict vy = a.vy;
  double* __restrict vz = a.vz;
  double* __restrict wx = a.wx;
  double* __restrict wy = a.wy;
  double* __restrict wz = a.wz;
  const double* __restrict fx = a.fx;
  const double* __restrict fy = a.fy;
  const double* __restrict fz = a.fz;
  const double* __restrict tx = a.tx;
  const double* __restrict ty = a.ty;
  const double* __restrict tz = a.tz;
  const double* __restrict inv_mass = a.inv_mass;
  const double* __restrict inv_inertia = a.inv_inertia;
#pragma omp simd
  for (std::int64_t i = begin; i < end; ++i) {
    const double k = h * inv_mass[i];
    vx[i] += k * fx[i];
    vy[i] += k * fy[i];
    vz[i] += k * fz[i];
    if constexpr (Rotation) {
      const double b = h * inv_inertia[i];
      wx[i] += b * tx[i];
      wy[i] += b * ty[i];
      wz[i] += b * tz[i];
    }
  }
}

// The half kick, the deformation, the drift and the drag's start of the next forces in one
// sweep; with Closing, the last step's closing half kick first, in the arithmetic of its own
// pass ((v + k f) + k f), so that deferring it changes no bit. Returns bit 0: some particle
// moved too far; bit 1: some particle needs the far-jump fix-up (its lanes are left out of
// bit 0: the fix-up pass checks them with their final positions). The drag is -gamma v, as
// start_with_drag (force_arrays.cpp) writes it.
template <bool Rotation, bool Check, bool Closing>
MM_SIMD_CLONES unsigned kick_and_drift(const IntegratorArrays& a, const DriftStep& st,
                                       const NeighborList::DisplacementCheck& check, std::int64_t begin,
                                       std::int64_t end, DragSums& drag) {
  double* __restrict x = a.x;
  double* __restrict y = a.y;
  double* __restrict z = a.z;
  double* __restrict vx = a.vx;
  double* __restrict vy = a.vy;
  double* __restrict vz = a.vz;
  double* __restrict wx = a.wx;
  double* __restrict wy = a.wy;
  double* __restrict wz = a.wz;
  double* __restrict fx = a.fx;
  double* __restrict fy = a.fy;
  double* __restrict fz = a.fz;
  double* __restrict tx = a.tx;
  double* __restrict ty = a.ty;
  double* __restrict tz = a.tz;
  const double* __restrict inv_mass = a.inv_mass;
  const double* __restrict inv_inertia = a.inv_inertia;
  const double* __restrict x_ref = check.x_ref;
  const double* __restrict y_ref = check.y_ref;
  const double* __restrict z_ref = check.z_ref;
  const double s = st.scale, dt = st.dt, h = 0.5 * st.dt, L = st.L, gb = st.gamma_b, gbr = st.gamma_br;
  unsigned far = 0, fix = 0;
  double v2 = 0.0, w2 = 0.0;
#pragma omp simd reduction(| : far, fix) reduction(+ : v2, w2)
  for (std::int64_t i = begin; i < end; ++i) {
    const double k = h * inv_mass[i];
    double vxi = vx[i], vyi = vy[i], vzi = vz[i];
    kick<Closing>(vxi, k, fx[i]);
    kick<Closing>(vyi, k, fy[i]);
    kick<Closing>(vzi, k, fz[i]);
    vx[i] = vxi;
    vy[i] = vyi;
    vz[i] = vzi;
    fx[i] = -gb * vxi;
    fy[i] = -gb * vyi;
    fz[i] = -gb * vzi;
    v2 += vxi * vxi + vyi * vyi + vzi * vzi;
    if constexpr (Rotation) {
      const double b = h * inv_inertia[i];
      double wxi = wx[i], wyi = wy[i], wzi = wz[i];
      kick<Closing>(wxi, b, tx[i]);
      kick<Closing>(wyi, b, ty[i]);
      kick<Closing>(wzi, b, tz[i]);
      wx[i] = wxi;
      wy[i] = wyi;
      wz[i] = wzi;
      tx[i] = -gbr * wxi;
      ty[i] = -gbr * wyi;
      tz[i] = -gbr * wzi;
      w2 += wxi * wxi + wyi * wyi + wzi * wzi;
    }
    const double xi = wrap_once(x[i] * s + vxi * dt, L);
    const double yi = wrap_once(y[i] * s + vyi * dt, L);
    const double zi = wrap_once(z[i] * s + vzi * dt, L);
    x[i] = xi;
    y[i] = yi;
    z[i] = zi;
    const bool inside = in_box(xi, L) & in_box(yi, L) & in_box(zi, L);
    fix |= inside ? 0u : 2u;
    if constexpr (Check) {
      const double dx = minimum_image(xi - x_ref[i] * check.L, check.L, check.half);
      const double dy = minimum_image(yi - y_ref[i] * check.L, check.L, check.half);
      const double dz = minimum_image(zi - z_ref[i] * check.L, check.L, check.half);
      const bool near = dx * dx + dy * dy + dz * dz <= check.allowed2;  // false for NaN
      far |= (inside & !near) ? 1u : 0u;
    }
  }
  drag.v2 += v2;
  drag.w2 += w2;
  return far | fix;
}

}  // namespace

void half_kick_particles(const IntegratorArrays& a, double dt, std::int64_t begin, std::int64_t end) {
  if (a.rotation) half_kick<true>(a, 0.5 * dt, begin, end);
  else half_kick<false>(a, 0.5 * dt, begin, end);
}

namespace {

template <bool Rotation, bool Closing>
unsigned kick_and_drift_checked(const IntegratorArrays& a, const DriftStep& step,
                                const NeighborList::DisplacementCheck* check, std::int64_t begin,
                                std::int64_t end, DragSums& drag) {
  static const NeighborList::DisplacementCheck none{};
  return check ? kick_and_drift<Rotation, true, Closing>(a, step, *check, begin, end, drag)
               : kick_and_drift<Rotation, false, Closing>(a, step, none, begin, end, drag);
}

}  // namespace

bool drift_particles(const IntegratorArrays& a, const DriftStep& step,
                     const NeighborList::DisplacementCheck* check, std::int64_t begin, std::int64_t end,
                     DragSums& drag) {
  const unsigned flags =
      a.rotation ? (step.close_kick ? kick_and_drift_checked<true, true>(a, step, check, begin, end, drag)
                                    : kick_and_drift_checked<true, false>(a, step, check, begin, end, drag))
                 : (step.close_kick ? kick_and_drift_checked<false, true>(a, step, check, begin, end, drag)
                                    : kick_and_drift_checked<false, false>(a, step, check, begin, end, drag));
  bool far = flags & 1u;
  if (flags & 2u)  // a jump of more than one box length, or NaN: rare, scalar
    for (std::int64_t i = begin; i < end; ++i) {
      if (in_box(a.x[i], step.L) && in_box(a.y[i], step.L) && in_box(a.z[i], step.L)) continue;
      wrap_far(a.x[i], step.L);
      wrap_far(a.y[i], step.L);
      wrap_far(a.z[i], step.L);
      if (check && check->too_far(static_cast<std::size_t>(i), a.x[i], a.y[i], a.z[i])) far = true;
    }
  return far;
}

}  // namespace mm::sim
