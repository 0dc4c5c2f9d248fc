#include "sim/engine/contact_forces.hpp"

#include <cmath>

#include "sim/contact/luding_normal.hpp"
#include "sim/contact/tangential_spring.hpp"

namespace mm::sim {

namespace {

inline double wrap(double d, double L, double half) {
  if (d > half) return d - L;
  if (d < -half) return d + L;
  return d;
}

template <bool Friction, bool Plastic>
ForceSums force_loop(Particles& p, NeighborList& list, const PeriodicCube& box,
                     const ContactParams& params, const ForceLoopOptions& o) {
  const std::size_t n = p.size();
  const double L = box.length, half = 0.5 * L;
  const double gamma_n = params.gamma_n;
  const TangentialLaw tangential(params);
  const double k2hat = params.k2hat();
  const double arm_shift = params.tangential_arm == TangentialArm::contact_point ? 0.5 : 0.0;
  ForceSums sums;
  double virial_trace = 0.0;
  if (o.contact_count) o.contact_count->assign(n, 0);
  if (o.records) o.records->clear();

  for (std::size_t i = 0; i < n; ++i) {
    const double xi = p.x[i], yi = p.y[i], zi = p.z[i], ai = p.radius[i];
    double fxi = 0.0, fyi = 0.0, fzi = 0.0, txi = 0.0, tyi = 0.0, tzi = 0.0;
    const std::uint32_t row_end = list.start[i + 1];
    for (std::uint32_t k = list.start[i]; k < row_end; ++k) {
      const std::uint32_t j = list.j[k];
      const double dx = wrap(xi - p.x[j], L, half);
      const double dy = wrap(yi - p.y[j], L, half);
      const double dz = wrap(zi - p.z[j], L, half);
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double aj = p.radius[j];
      const double rsum = ai + aj;
      if (r2 >= rsum * rsum) {  // not in contact: forget the history
        if constexpr (Plastic) list.delta_max[k] = 0.0;
        if constexpr (Friction) {
          list.xi_x[k] = list.xi_y[k] = list.xi_z[k] = 0.0;
          list.sliding[k] = 0;
        }
        continue;
      }
      const double r = std::sqrt(r2);
      const double inv_r = 1.0 / r;
      const Vec3 nrm(dx * inv_r, dy * inv_r, dz * inv_r);  // from j to i
      const double delta = rsum - r;
      const Vec3 dv(p.vx[i] - p.vx[j], p.vy[i] - p.vy[j], p.vz[i] - p.vz[j]);
      const double vn = dv.dot(nrm);  // > 0: separating; delta_dot = -vn

      double f_hys;
      double dmax = 0.0;
      if constexpr (Plastic) {
        const LudingPairLaw law(params, ai * aj / rsum);
        dmax = list.delta_max[k];
        f_hys = law.force(delta, dmax);
        list.delta_max[k] = dmax;
        if (o.elastic_energy) sums.elastic_energy += law.elastic_energy(delta, dmax);
      } else {
        f_hys = k2hat * delta;
        if (o.elastic_energy) sums.elastic_energy += 0.5 * k2hat * delta * delta;
      }
      const double f_n = f_hys - gamma_n * vn;
      Vec3 force = f_n * nrm;
      Vec3 f_t = Vec3::Zero();
      if constexpr (Friction) {
        const double li = ai - 0.5 * delta, lj = aj - 0.5 * delta;  // centre to contact point
        const Vec3 wi(p.wx[i], p.wy[i], p.wz[i]), wj(p.wx[j], p.wy[j], p.wz[j]);
        const double vi_arm = ai - arm_shift * delta, vj_arm = aj - arm_shift * delta;
        const Vec3 v_rel = dv - (vi_arm * wi + vj_arm * wj).cross(nrm);
        const Vec3 v_t = v_rel - v_rel.dot(nrm) * nrm;
        Vec3 spring(list.xi_x[k], list.xi_y[k], list.xi_z[k]);
        bool sliding = list.sliding[k];
        f_t = tangential_force(tangential, spring, sliding, nrm, v_t, o.dt, f_n, delta).force;
        list.sliding[k] = sliding;
        list.xi_x[k] = spring.x();
        list.xi_y[k] = spring.y();
        list.xi_z[k] = spring.z();
        force += f_t;
        if (o.elastic_energy) sums.elastic_energy += 0.5 * tangential.kt * spring.squaredNorm();
        // Torques about each centre: both contact arms point against the tangential force.
        const Vec3 nxf = nrm.cross(f_t);
        txi -= li * nxf.x();
        tyi -= li * nxf.y();
        tzi -= li * nxf.z();
        p.tx[j] -= lj * nxf.x();
        p.ty[j] -= lj * nxf.y();
        p.tz[j] -= lj * nxf.z();
      }
      fxi += force.x();
      fyi += force.y();
      fzi += force.z();
      p.fx[j] -= force.x();
      p.fy[j] -= force.y();
      p.fz[j] -= force.z();
      ++sums.contacts;
      if (o.full_virial) {
        const Vec3 l(dx, dy, dz);
        sums.virial += force * l.transpose();
      } else {
        virial_trace += force.x() * dx + force.y() * dy + force.z() * dz;
      }
      if (o.contact_count) {
        ++(*o.contact_count)[i];
        ++(*o.contact_count)[j];
      }
      if (o.records) {
        const Vec3 fn_vec = f_n * nrm;
        o.records->push_back({static_cast<std::uint32_t>(i), j, {dx, dy, dz},
                              {fn_vec.x(), fn_vec.y(), fn_vec.z()}, {f_t.x(), f_t.y(), f_t.z()},
                              delta, dmax});
      }
    }
    p.fx[i] += fxi;
    p.fy[i] += fyi;
    p.fz[i] += fzi;
    if constexpr (Friction) {
      p.tx[i] += txi;
      p.ty[i] += tyi;
      p.tz[i] += tzi;
    }
  }
  if (!o.full_virial) sums.virial.diagonal().setConstant(virial_trace / 3.0);
  return sums;
}

void add_background_damping(Particles& p, const ContactParams& params) {
  const double gb = params.gamma_b(), gbr = params.gamma_br();
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    p.fx[i] -= gb * p.vx[i];
    p.fy[i] -= gb * p.vy[i];
    p.fz[i] -= gb * p.vz[i];
  }
  if (p.has_rotation())
    for (std::size_t i = 0; i < n; ++i) {
      p.tx[i] -= gbr * p.wx[i];
      p.ty[i] -= gbr * p.wy[i];
      p.tz[i] -= gbr * p.wz[i];
    }
}

}  // namespace

ForceSums compute_forces(Particles& p, NeighborList& list, const PeriodicCube& box,
                         const ContactParams& params, const ForceLoopOptions& options) {
  std::fill(p.fx.begin(), p.fx.end(), 0.0);
  std::fill(p.fy.begin(), p.fy.end(), 0.0);
  std::fill(p.fz.begin(), p.fz.end(), 0.0);
  std::fill(p.tx.begin(), p.tx.end(), 0.0);
  std::fill(p.ty.begin(), p.ty.end(), 0.0);
  std::fill(p.tz.begin(), p.tz.end(), 0.0);
  const bool plastic = params.k1_over_k < 1.0 && params.phi_f > 0.0;
  const bool friction = params.frictional();
  ForceSums sums;
  if (friction && plastic) sums = force_loop<true, true>(p, list, box, params, options);
  else if (friction) sums = force_loop<true, false>(p, list, box, params, options);
  else if (plastic) sums = force_loop<false, true>(p, list, box, params, options);
  else sums = force_loop<false, false>(p, list, box, params, options);
  add_background_damping(p, params);
  return sums;
}

}  // namespace mm::sim
