#include "sim/engine/contact_forces.hpp"

#include <algorithm>
#include <cmath>
#include <omp.h>

#include "sim/contact/luding_normal.hpp"
#include "sim/contact/tangential_spring.hpp"

namespace mm::sim {

namespace {

// Where one thread accumulates forces: its own arrays, so the half list needs no atomics.
struct ForceTarget {
  double *fx, *fy, *fz, *tx, *ty, *tz;
  std::uint32_t* count;  // per-particle contact counts, or null
};

struct ThreadSums {
  Eigen::Matrix3d virial = Eigen::Matrix3d::Zero();
  double virial_trace = 0.0, elastic_energy = 0.0, dissipation = 0.0, viscous_virial = 0.0;
  std::size_t contacts = 0;
};

// Rows [row_begin, row_end) of the half list. History entries belong to their row, so threads
// working on different rows never write the same entry.
template <bool Friction, bool Plastic>
void force_rows(std::size_t row_begin, std::size_t row_end, const Particles& p, NeighborList& list,
                const PeriodicCube& box, const ContactParams& params, const ForceLoopOptions& o,
                const ForceTarget& out, ThreadSums& sums, std::vector<ContactRecord>* records) {
  const double L = box.length, half = 0.5 * L;
  const double gamma_n = params.gamma_n;
  const TangentialLaw tangential(params);
  const double k2hat = params.k2hat();
  const double arm_shift = params.tangential_arm == TangentialArm::contact_point ? 0.5 : 0.0;
  // Local accumulators: `sums` could alias the history arrays, which would force a store per pair.
  double dissipation = 0.0, viscous_virial = 0.0;

  for (std::size_t i = row_begin; i < row_end; ++i) {
    const double xi = p.x[i], yi = p.y[i], zi = p.z[i], ai = p.radius[i];
    double fxi = 0.0, fyi = 0.0, fzi = 0.0, txi = 0.0, tyi = 0.0, tzi = 0.0;
    const std::uint32_t k_end = list.start[i + 1];
    for (std::uint32_t k = list.start[i]; k < k_end; ++k) {
      const std::uint32_t j = list.j[k];
      const double dx = minimum_image(xi - p.x[j], L, half);
      const double dy = minimum_image(yi - p.y[j], L, half);
      const double dz = minimum_image(zi - p.z[j], L, half);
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
        const double dmax_before = list.delta_max[k];
        dmax = dmax_before;
        f_hys = law.force(delta, dmax);
        list.delta_max[k] = dmax;
        if (dmax != dmax_before) dissipation += law.plastic_dissipation(delta, dmax_before, dmax);
        if (o.elastic_energy) sums.elastic_energy += law.elastic_energy(delta, dmax);
      } else {
        f_hys = k2hat * delta;
        if (o.elastic_energy) sums.elastic_energy += 0.5 * k2hat * delta * delta;
      }
      const double f_n = f_hys - gamma_n * vn;
      dissipation += gamma_n * vn * vn * o.dt;
      viscous_virial -= gamma_n * vn * r;
      Vec3 force = f_n * nrm;
      Vec3 f_t = Vec3::Zero();
      if constexpr (Friction) {
        const Vec3 wi(p.wx[i], p.wy[i], p.wz[i]), wj(p.wx[j], p.wy[j], p.wz[j]);
        const double vi_arm = ai - arm_shift * delta, vj_arm = aj - arm_shift * delta;
        const Vec3 v_rel = dv - (vi_arm * wi + vj_arm * wj).cross(nrm);
        const Vec3 v_t = v_rel - v_rel.dot(nrm) * nrm;
        Vec3 spring(list.xi_x[k], list.xi_y[k], list.xi_z[k]);
        bool sliding = list.sliding[k];
        const TangentialResult tr = tangential_force(tangential, spring, sliding, nrm, v_t, o.dt, f_n, delta);
        f_t = tr.force;
        dissipation += tangential.gamma_t * v_t.squaredNorm() * o.dt + tr.slip_dissipation;
        list.sliding[k] = sliding;
        list.xi_x[k] = spring.x();
        list.xi_y[k] = spring.y();
        list.xi_z[k] = spring.z();
        force += f_t;
        if (o.elastic_energy) sums.elastic_energy += 0.5 * tangential.kt * spring.squaredNorm();
        // Torques about each centre: both contact arms point against the tangential force.
        const double li = ai - 0.5 * delta, lj = aj - 0.5 * delta;
        const Vec3 nxf = nrm.cross(f_t);
        txi -= li * nxf.x();
        tyi -= li * nxf.y();
        tzi -= li * nxf.z();
        out.tx[j] -= lj * nxf.x();
        out.ty[j] -= lj * nxf.y();
        out.tz[j] -= lj * nxf.z();
      }
      fxi += force.x();
      fyi += force.y();
      fzi += force.z();
      out.fx[j] -= force.x();
      out.fy[j] -= force.y();
      out.fz[j] -= force.z();
      ++sums.contacts;
      if (o.full_virial) sums.virial += force * Vec3(dx, dy, dz).transpose();
      else sums.virial_trace += force.x() * dx + force.y() * dy + force.z() * dz;
      if (out.count) {
        ++out.count[i];
        ++out.count[j];
      }
      if (records) {
        const Vec3 fn_vec = f_n * nrm;
        records->push_back({static_cast<std::uint32_t>(i), j, {dx, dy, dz},
                            {fn_vec.x(), fn_vec.y(), fn_vec.z()}, {f_t.x(), f_t.y(), f_t.z()},
                            delta, dmax});
      }
    }
    out.fx[i] += fxi;
    out.fy[i] += fyi;
    out.fz[i] += fzi;
    if constexpr (Friction) {
      out.tx[i] += txi;
      out.ty[i] += tyi;
      out.tz[i] += tzi;
    }
  }
  sums.dissipation += dissipation;
  sums.viscous_virial += viscous_virial;
}

// Splits the rows so that every thread gets about the same number of list entries.
std::size_t row_split(const NeighborList& list, std::size_t part, std::size_t parts) {
  const std::size_t n = list.rows();
  if (part == 0) return 0;
  if (part >= parts) return n;
  const std::uint32_t target = static_cast<std::uint32_t>(
      static_cast<double>(list.start[n]) * static_cast<double>(part) / static_cast<double>(parts));
  return static_cast<std::size_t>(std::lower_bound(list.start.begin(), list.start.end() - 1, target) -
                                  list.start.begin());
}

template <bool Friction, bool Plastic>
ForceSums force_loop(Particles& p, NeighborList& list, const PeriodicCube& box,
                     const ContactParams& params, const ForceLoopOptions& o, ForceWorkspace& ws) {
  const std::size_t n = p.size();
  // Threads pay only for systems big enough to amortise the reduction.
  const int threads = n >= 2000 ? std::max(1, omp_get_max_threads()) : 1;
  if (o.contact_count) o.contact_count->assign(n, 0);
  if (o.records) o.records->clear();
  std::vector<ThreadSums> sums(threads);
  if (threads == 1) {
    const ForceTarget out{p.fx.data(), p.fy.data(), p.fz.data(), p.tx.data(), p.ty.data(),
                          p.tz.data(), o.contact_count ? o.contact_count->data() : nullptr};
    force_rows<Friction, Plastic>(0, n, p, list, box, params, o, out, sums[0], o.records);
  } else {
    const int arrays = Friction ? 6 : 3;
    ws.buffer.resize(static_cast<std::size_t>(threads) * arrays * n);
    ws.counts.resize(o.contact_count ? static_cast<std::size_t>(threads) * n : 0);
    ws.records.resize(threads);
#pragma omp parallel num_threads(threads)
    {
      const int t = omp_get_thread_num();
      double* base = ws.buffer.data() + static_cast<std::size_t>(t) * arrays * n;
      std::fill(base, base + arrays * n, 0.0);
      std::uint32_t* count = o.contact_count ? ws.counts.data() + static_cast<std::size_t>(t) * n : nullptr;
      if (count) std::fill(count, count + n, 0u);
      const ForceTarget out{base, base + n, base + 2 * n, Friction ? base + 3 * n : nullptr,
                            Friction ? base + 4 * n : nullptr, Friction ? base + 5 * n : nullptr, count};
      std::vector<ContactRecord>* rec = o.records ? &ws.records[t] : nullptr;
      if (rec) rec->clear();
      force_rows<Friction, Plastic>(row_split(list, t, threads), row_split(list, t + 1, threads), p,
                                    list, box, params, o, out, sums[t], rec);
#pragma omp barrier
      // Reduction over threads, in a fixed order: same thread count, same result.
      double* targets[6] = {p.fx.data(), p.fy.data(), p.fz.data(),
                            Friction ? p.tx.data() : nullptr, Friction ? p.ty.data() : nullptr,
                            Friction ? p.tz.data() : nullptr};
#pragma omp for schedule(static)
      for (std::size_t i = 0; i < n; ++i) {
        for (int a = 0; a < arrays; ++a) {
          double s = 0.0;
          for (int u = 0; u < threads; ++u) s += ws.buffer[(static_cast<std::size_t>(u) * arrays + a) * n + i];
          targets[a][i] += s;
        }
        if (o.contact_count) {
          std::uint32_t c = 0;
          for (int u = 0; u < threads; ++u) c += ws.counts[static_cast<std::size_t>(u) * n + i];
          (*o.contact_count)[i] = c;
        }
      }
    }
    if (o.records)
      for (int t = 0; t < threads; ++t) o.records->insert(o.records->end(), ws.records[t].begin(), ws.records[t].end());
  }
  ForceSums total;
  double trace = 0.0;
  for (const ThreadSums& s : sums) {
    total.virial += s.virial;
    trace += s.virial_trace;
    total.contacts += s.contacts;
    total.elastic_energy += s.elastic_energy;
    total.dissipation += s.dissipation;
    total.viscous_virial += s.viscous_virial;
  }
  if (!o.full_virial) total.virial.diagonal().setConstant(trace / 3.0);
  return total;
}

// Adds the damping forces; returns the energy they dissipate in a step of dt.
double add_background_damping(Particles& p, const ContactParams& params, double dt) {
  const double gb = params.gamma_b(), gbr = params.gamma_br();
  const std::size_t n = p.size();
  double v2 = 0.0, w2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    p.fx[i] -= gb * p.vx[i];
    p.fy[i] -= gb * p.vy[i];
    p.fz[i] -= gb * p.vz[i];
    v2 += p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
  }
  if (p.has_rotation())
    for (std::size_t i = 0; i < n; ++i) {
      p.tx[i] -= gbr * p.wx[i];
      p.ty[i] -= gbr * p.wy[i];
      p.tz[i] -= gbr * p.wz[i];
      w2 += p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i];
    }
  return (gb * v2 + gbr * w2) * dt;
}

}  // namespace

ForceSums compute_forces(Particles& p, NeighborList& list, const PeriodicCube& box,
                         const ContactParams& params, const ForceLoopOptions& options,
                         ForceWorkspace& workspace) {
  for (auto* v : {&p.fx, &p.fy, &p.fz, &p.tx, &p.ty, &p.tz}) std::fill(v->begin(), v->end(), 0.0);
  const bool plastic = params.plastic();
  const bool friction = params.frictional();
  ForceSums sums;
  if (friction && plastic) sums = force_loop<true, true>(p, list, box, params, options, workspace);
  else if (friction) sums = force_loop<true, false>(p, list, box, params, options, workspace);
  else if (plastic) sums = force_loop<false, true>(p, list, box, params, options, workspace);
  else sums = force_loop<false, false>(p, list, box, params, options, workspace);
  sums.dissipation += add_background_damping(p, params, options.dt);
  return sums;
}

}  // namespace mm::sim
