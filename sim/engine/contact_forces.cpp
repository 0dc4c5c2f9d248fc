#include "sim/engine/contact_forces.hpp"

#include <algorithm>
#include <cmath>
#include <omp.h>
#include <stdexcept>

#include "sim/contact/luding_normal.hpp"
#include "sim/contact/tangential_spring.hpp"
#include "sim/engine/contact_batch.hpp"
#include "sim/engine/force_arrays.hpp"
#include "sim/engine/force_rows.hpp"

namespace mm::sim {

namespace {

// Rows [row_begin, row_end) of the half list. History entries belong to their row, so threads
// working on different rows never write the same entry. Measure: the rare steps that also want
// the full virial, the elastic energy, contact counts, records and pairs (the others pay nothing for them).
// Raw __restrict pointers: through std::vector every force store could alias the positions, and
// the compiler would reload particle i's state after each contact. Budget: count the dissipation.
template <bool Friction, bool Plastic, bool Measure, bool Budget>
void force_rows(std::size_t row_begin, std::size_t row_end, const Particles& p, NeighborList& list,
                const PeriodicCube& box, const ContactParams& params, const ForceLoopOptions& o,
                const ForceTarget& out, ThreadSums& sums, std::vector<ContactRecord>* records,
                ContactPairs* pairs) {
  const double L = box.length, half = 0.5 * L;
  const double gamma_n = params.gamma_n;
  const TangentialLaw tangential(params);
  const double k2hat = params.k2hat();
  const LudingPairFactory pair_law(params);
  const double arm_shift = params.tangential_arm == TangentialArm::contact_point ? 0.5 : 0.0;
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict z = p.z.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict vz = p.vz.data();
  const double* __restrict wx = p.wx.data();
  const double* __restrict wy = p.wy.data();
  const double* __restrict wz = p.wz.data();
  const double* __restrict radius = p.radius.data();
  double* __restrict fx = out.fx;
  double* __restrict fy = out.fy;
  double* __restrict fz = out.fz;
  double* __restrict tx = out.tx;
  double* __restrict ty = out.ty;
  double* __restrict tz = out.tz;
  const std::uint32_t* __restrict start = list.start.data();
  const std::uint32_t* __restrict neighbour = list.j.data();
  double* __restrict delta_max = list.delta_max.data();
  double* __restrict xi_x = list.xi_x.data();
  double* __restrict xi_y = list.xi_y.data();
  double* __restrict xi_z = list.xi_z.data();
  std::uint8_t* __restrict sliding_state = list.sliding.data();
  // Local accumulators; the dashpot dissipation is summed as gamma v^2 and multiplied by dt once.
  double dashpot_power = 0.0, slip_dissipation = 0.0, viscous_virial = 0.0, virial_trace = 0.0;
  std::size_t contacts = 0;

  for (std::size_t i = row_begin; i < row_end; ++i) {
    const double xi = x[i], yi = y[i], zi = z[i], ai = radius[i];
    const Vec3 vi(vx[i], vy[i], vz[i]);
    const Vec3 wi = Friction ? Vec3(wx[i], wy[i], wz[i]) : Vec3::Zero();
    double fxi = 0.0, fyi = 0.0, fzi = 0.0, txi = 0.0, tyi = 0.0, tzi = 0.0;
    const std::uint32_t k_end = start[i + 1];
    for (std::uint32_t k = start[i]; k < k_end; ++k) {
      const std::uint32_t j = neighbour[k];
      const double dx = minimum_image(xi - x[j], L, half);
      const double dy = minimum_image(yi - y[j], L, half);
      const double dz = minimum_image(zi - z[j], L, half);
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double aj = radius[j];
      const double rsum = ai + aj;
      if (r2 >= rsum * rsum) {  // not in contact: forget the history
        if constexpr (Plastic) delta_max[k] = 0.0;
        if constexpr (Friction) {
          xi_x[k] = xi_y[k] = xi_z[k] = 0.0;
          sliding_state[k] = 0;
        }
        continue;
      }
      const double r = std::sqrt(r2);
      const double inv_r = 1.0 / r;
      const Vec3 nrm(dx * inv_r, dy * inv_r, dz * inv_r);  // from j to i
      const double delta = rsum - r;
      const Vec3 dv = vi - Vec3(vx[j], vy[j], vz[j]);
      const double vn = dv.dot(nrm);  // > 0: separating; delta_dot = -vn

      double f_hys;
      double dmax = 0.0;
      if constexpr (Plastic) {
        const LudingPairLaw law = pair_law(ai * aj / rsum);
        const double dmax_before = delta_max[k];
        dmax = dmax_before;
        f_hys = law.force(delta, dmax);
        delta_max[k] = dmax;
        if (Budget && dmax != dmax_before) slip_dissipation += law.plastic_dissipation(delta, dmax_before, dmax);
        if (Measure && o.elastic_energy) sums.elastic_energy += law.elastic_energy(delta, dmax);
      } else {
        f_hys = k2hat * delta;
        if (Measure && o.elastic_energy) sums.elastic_energy += 0.5 * k2hat * delta * delta;
      }
      const double f_n = f_hys - gamma_n * vn;
      if constexpr (Budget) {
        dashpot_power += gamma_n * vn * vn;
        viscous_virial -= gamma_n * vn * r;
      }
      Vec3 force = f_n * nrm;
      Vec3 f_t = Vec3::Zero();
      double tjx = 0.0, tjy = 0.0, tjz = 0.0;  // the torque contribution on j (subtracted)
      if constexpr (Friction) {
        const Vec3 wj(wx[j], wy[j], wz[j]);
        const double vi_arm = ai - arm_shift * delta, vj_arm = aj - arm_shift * delta;
        const Vec3 v_rel = dv - (vi_arm * wi + vj_arm * wj).cross(nrm);
        const Vec3 v_t = v_rel - v_rel.dot(nrm) * nrm;
        Vec3 spring(xi_x[k], xi_y[k], xi_z[k]);
        bool sliding = sliding_state[k];
        const TangentialResult tr = tangential_force(tangential, spring, sliding, nrm, v_t, o.dt, f_n, delta);
        f_t = tr.force;
        if constexpr (Budget) {
          dashpot_power += tangential.gamma_t * v_t.squaredNorm();
          slip_dissipation += tr.slip_dissipation;
        }
        sliding_state[k] = sliding;
        xi_x[k] = spring.x();
        xi_y[k] = spring.y();
        xi_z[k] = spring.z();
        force += f_t;
        if (Measure && o.elastic_energy) sums.elastic_energy += 0.5 * tangential.kt * spring.squaredNorm();
        // Torques about each centre: both contact arms point against the tangential force.
        const double li = ai - 0.5 * delta, lj = aj - 0.5 * delta;
        const Vec3 nxf = nrm.cross(f_t);
        txi -= li * nxf.x();
        tyi -= li * nxf.y();
        tzi -= li * nxf.z();
        tjx = lj * nxf.x();
        tjy = lj * nxf.y();
        tjz = lj * nxf.z();
      }
      fxi += force.x();
      fyi += force.y();
      fzi += force.z();
      if (out.defers(j)) {
        out.defer<Friction>(j, -force.x(), -force.y(), -force.z(), -tjx, -tjy, -tjz);
      } else {
        if constexpr (Friction) {
          tx[j] -= tjx;
          ty[j] -= tjy;
          tz[j] -= tjz;
        }
        fx[j] -= force.x();
        fy[j] -= force.y();
        fz[j] -= force.z();
      }
      ++contacts;
      if (Measure && o.full_virial) {
        const double l[3] = {dx, dy, dz};
        for (int r_ = 0; r_ < 3; ++r_)
          for (int c = 0; c < 3; ++c) sums.virial(r_, c) += force[r_] * l[c];
      } else {
        virial_trace += force.x() * dx + force.y() * dy + force.z() * dz;
      }
      if (Measure && out.count) {
        ++out.count[i];
        ++out.count[j];
      }
      if (Measure && records) {
        const Vec3 fn_vec = f_n * nrm;
        records->push_back({static_cast<std::uint32_t>(i), j, {dx, dy, dz},
                            {fn_vec.x(), fn_vec.y(), fn_vec.z()}, {f_t.x(), f_t.y(), f_t.z()},
                            delta, dmax});
      }
      if (Measure && pairs) {
        pairs->i.push_back(static_cast<std::uint32_t>(i));
        pairs->j.push_back(j);
      }
    }
    if (out.defers(i)) {
      out.defer<Friction>(i, fxi, fyi, fzi, txi, tyi, tzi);
      continue;
    }
    fx[i] += fxi;
    fy[i] += fyi;
    fz[i] += fzi;
    if constexpr (Friction) {
      tx[i] += txi;
      ty[i] += tyi;
      tz[i] += tzi;
    }
  }
  sums.dissipation += dashpot_power * o.dt + slip_dissipation;
  sums.viscous_virial += viscous_virial;
  sums.virial_trace += virial_trace;
  sums.contacts += contacts;
}

// Starts forces (and torques) at the background damping, -gamma_b v (-gamma_br omega): the
// contacts add to them. Returns the energy the damping dissipates in a step of dt. (Serial: with
// threads, the reduction over threads does the same in its pass.)
double start_with_background_damping(Particles& p, const ContactParams& params, double dt) {
  const double gb = params.gamma_b(), gbr = params.gamma_br();
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  const double v2 = start_with_drag(p.fx.data(), p.vx.data(), gb, 0, n) +
                    start_with_drag(p.fy.data(), p.vy.data(), gb, 0, n) +
                    start_with_drag(p.fz.data(), p.vz.data(), gb, 0, n);
  double w2 = 0.0;
  if (p.has_rotation())
    w2 = start_with_drag(p.tx.data(), p.wx.data(), gbr, 0, n) + start_with_drag(p.ty.data(), p.wy.data(), gbr, 0, n) +
         start_with_drag(p.tz.data(), p.wz.data(), gbr, 0, n);
  return (gb * v2 + gbr * w2) * dt;
}

// TeamSteps' loop: several evaluations in one parallel region. Thread 0 runs the caller's step
// between them while the others wait at the barrier: two TeamBarriers a step (~0.2-0.4 us)
// where a region's start and end made a system call each (~2.5 us, team_barrier.hpp).
template <class Start, class Prepare, class Part, class OneThread, class Gather, class Total>
void team_steps(const TeamSteps& steps, int threads, TeamBarrier& barrier, const Start& start,
                const Prepare& prepare, const Part& part, const OneThread& on_one_thread, bool& outdated,
                const Gather& gather, const Total& total) {
  bool go = true;  // written by thread 0 only, read by all after a barrier
  const auto next = [&] {
    go = steps.begin();
    if (!go) return;
    start();
    if (threads > 1) prepare();
  };
  const auto close = [&] {
    if (threads > 1) gather();
    go = steps.end(total());
  };
  if (threads == 1) {
    for (next(); go; next()) {
      outdated = !on_one_thread();
      close();
      if (!go) break;
    }
    return;
  }
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    // OpenMP gave fewer threads than the split was made for: thread 0 does it all, as force_loop
    const bool full = omp_get_num_threads() == threads;
    if (full || t == 0)
      for (;;) {
        if (t == 0 && go) next();
        if (full) barrier.wait(threads);
        if (!go) break;
        if (full) part(t);
        else outdated = !on_one_thread();
        if (full) barrier.wait(threads);  // every thread's adds and sums are in
        if (t == 0) close();
      }
  }
}

template <bool Friction, bool Plastic, bool Measure, bool Budget>
ForceSums force_loop(Particles& p, NeighborList& list, const PeriodicCube& box,
                     const ContactParams& params, const ForceLoopOptions& o, ForceWorkspace& ws,
                     const TeamSteps* steps = nullptr) {
  const std::size_t n = p.size();
  const int threads = o.one_thread ? 1 : force_loop_threads(list, n);
  // energy the background damping dissipates in this step (known already if the drift started it)
  double damping = 0.0;
  if (o.contact_count) o.contact_count->assign(n, 0);
  if (o.records) o.records->clear();
  if (o.pairs) o.pairs->clear();
  std::vector<ThreadSums> sums(threads);
  if (ws.batches.size() < static_cast<std::size_t>(threads)) ws.batches.resize(threads);
  if (!Measure && !o.one_pass) ws.entry_rows.update(list, threads);
  const bool prefetch = o.prefetch.value_or(n >= kPrefetchParticles);
  // Ordinary steps take the batched loop; measuring steps (and tests asking for the reference)
  // the one-pass loop, which also writes counts, records and the full virial.
  auto rows = [&](std::size_t begin, std::size_t end, const ForceTarget& out, int t,
                  std::vector<ContactRecord>* records, ContactPairs* pairs) {
    if (!Measure && !o.one_pass)
      batched_force_rows<Friction, Plastic, Budget>(begin, end, p, list, box, params, o.dt, prefetch,
                                                    ws.entry_rows.row.data(), out, sums[t],
                                                    ws.batches[t]);
    else
      force_rows<Friction, Plastic, Measure, Budget>(begin, end, p, list, box, params, o, out, sums[t], records,
                                                     pairs);
  };
  // The whole evaluation on the calling thread: one thread, or a team smaller than the split.
  // False, and no contact added, when drift_first moved a particle too far for the list.
  auto on_one_thread = [&]() {
    if (o.drift_first && o.drift_first->drift(0, static_cast<std::int64_t>(n), 0)) return false;
    if (!o.drag_started && !o.drift_first) damping = start_with_background_damping(p, params, o.dt);
    const ForceTarget out{p.fx.data(), p.fy.data(), p.fz.data(), p.tx.data(), p.ty.data(),
                          p.tz.data(), o.contact_count ? o.contact_count->data() : nullptr};
    rows(0, n, out, 0, o.records, o.pairs);
    return true;
  };
  bool outdated = false;  // drift_first moved a particle too far for the list
  // What each evaluation starts from (TeamSteps runs several).
  auto start_evaluation = [&] {
    damping = o.drag_started.value_or(0.0);
    for (ThreadSums& s : sums) s = ThreadSums{};
    outdated = false;
  };
  const int arrays = Friction ? 6 : 3;
  const double gb = params.gamma_b(), gbr = params.gamma_br();
  double* const targets[6] = {p.fx.data(), p.fy.data(), p.fz.data(),
                              Friction ? p.tx.data() : nullptr, Friction ? p.ty.data() : nullptr,
                              Friction ? p.tz.data() : nullptr};
  const double* const velocity[6] = {p.vx.data(), p.vy.data(), p.vz.data(),
                                     Friction ? p.wx.data() : nullptr, Friction ? p.wy.data() : nullptr,
                                     Friction ? p.wz.data() : nullptr};
  const double drag[6] = {gb, gb, gb, gbr, gbr, gbr};
  std::vector<double>& damping_power = ws.damping_power;  // sum gamma v^2 of each thread's share
  const ForceTarget direct{targets[0], targets[1], targets[2], targets[3], targets[4], targets[5], nullptr};
  // Before the threads' evaluation, on one thread.
  auto prepare_threads = [&] {
    // Each particle's contributions arrive in list order whatever the thread count
    // (thread_split.hpp): the forces are those of one thread, bit for bit.
    ws.split.update(list, threads);
    // zeroed here, not by each thread: a thread OpenMP did not start must leave nothing behind
    ws.counts.assign(o.contact_count ? static_cast<std::size_t>(threads) * n : 0, 0u);
    ws.records.resize(threads);
    for (auto& r : ws.records) r.clear();
    ws.pairs.resize(threads);
    for (auto& r : ws.pairs) r.clear();
    ws.deferred.resize(threads);
    for (auto& d : ws.deferred) d.clear();
    ws.moved_far.assign(threads, 0);
    damping_power.assign(threads, 0.0);
  };
  // Thread t's part of the evaluation, in a team of `threads`.
  auto threads_part = [&](int t) {
    const std::size_t row_begin = ws.split.rows_at[t], row_end = ws.split.rows_at[t + 1];
    if (o.drift_first) {
      ws.moved_far[t] = o.drift_first->drift(static_cast<std::int64_t>(row_begin),
                                             static_cast<std::int64_t>(row_end), t);
      ws.barrier.wait(threads);  // every particle drifted; every thread's answer known
    }
    bool far_somewhere = false;  // each thread reads the same answers: all go on or none
    for (const std::uint8_t far : ws.moved_far)
      if (far) far_somewhere = true;
    if (t == 0) outdated = far_somewhere;
    if (far_somewhere) return;
    // The particles this thread adds to first start at the drag, as with one thread, unless
    // the drift has started every particle already (drag_started, System::advance_positions).
    double power = 0.0;
    if (!o.drag_started && !o.drift_first)
      for (const auto& [b, e] : ws.split.first_runs[t])
        for (int a = 0; a < arrays; ++a) power += drag[a] * start_with_drag(targets[a], velocity[a], drag[a], b, e);
    damping_power[t] = power;
    ForceTarget out = direct;
    out.count = o.contact_count ? ws.counts.data() + static_cast<std::size_t>(t) * n : nullptr;
    out.first = ws.split.first.data();
    out.thread = static_cast<std::uint16_t>(t);
    out.deferred = &ws.deferred[t];
    const bool timed = ws.split.balances(n);
    const double started = timed ? omp_get_wtime() : 0.0;
    rows(row_begin, row_end, out, t, o.records ? &ws.records[t] : nullptr, o.pairs ? &ws.pairs[t] : nullptr);
    if (timed) ws.split.record(t, omp_get_wtime() - started, list.start[row_end] - list.start[row_begin]);
    ws.barrier.wait(threads);
    // Deferred contributions, thread after thread: thread u's go to particles of threads
    // below it, which are done now, and of u itself; the last thread's only to its own.
    for (int u = 1; u < threads; ++u) {
      if (t == u) add_deferred<Friction>(ws.deferred[u], out);
      if (u + 1 < threads) ws.barrier.wait(threads);
    }
    // This thread's particles are complete: no higher thread adds to them (j > i).
    const std::int64_t begin = static_cast<std::int64_t>(row_begin), end = static_cast<std::int64_t>(row_end);
    if (o.contact_count)
      for (std::int64_t i = begin; i < end; ++i) {
        std::uint32_t c = 0;
        for (int u = 0; u < threads; ++u) c += ws.counts[static_cast<std::size_t>(u) * n + i];
        (*o.contact_count)[i] = c;
      }
  };
  // After the threads' evaluation, on one thread.
  auto gather_threads = [&] {
    for (double power : damping_power) damping += power * o.dt;  // zeros if the drift started the drag
    if (o.records)
      for (int t = 0; t < threads; ++t) o.records->insert(o.records->end(), ws.records[t].begin(), ws.records[t].end());
    if (o.pairs)
      for (int t = 0; t < threads; ++t) {
        o.pairs->i.insert(o.pairs->i.end(), ws.pairs[t].i.begin(), ws.pairs[t].i.end());
        o.pairs->j.insert(o.pairs->j.end(), ws.pairs[t].j.begin(), ws.pairs[t].j.end());
      }
  };
  // The evaluation's sums, once all its contacts are added.
  auto total_sums = [&]() {
    if (outdated) {
      ForceSums none;
      none.list_outdated = true;
      return none;
    }
    // the drag the drift started (the loops above added nothing to `damping` then)
    if (o.drift_first) damping = o.drift_first->drag_energy();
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
    total.dissipation += damping;
    return total;
  };

  if (steps) {
    team_steps(*steps, threads, ws.barrier, start_evaluation, prepare_threads, threads_part, on_one_thread,
               outdated, gather_threads, total_sums);
    return ForceSums{};
  }
  start_evaluation();
  if (threads == 1) {
    outdated = !on_one_thread();
    return total_sums();
  }
  prepare_threads();
#pragma omp parallel num_threads(threads)
  {
    // OpenMP gave fewer threads than the split was made for: one of them does it all (its
    // damping_power stays zero: `damping` has the energy).
    if (omp_get_num_threads() == threads) threads_part(omp_get_thread_num());
    else if (omp_get_thread_num() == 0) outdated = !on_one_thread();
  }
  gather_threads();
  return total_sums();
}

}  // namespace

void EntryRows::update(const NeighborList& list, int threads) {
  if (revision == list.revision() && row.size() == list.j.size()) return;
  row.resize(list.j.size());
  on_own_particles(list.rows(), threads, list.start, [&](std::size_t begin, std::size_t end, int) {
    for (std::size_t i = begin; i < end; ++i)
      std::fill(row.begin() + list.start[i], row.begin() + list.start[i + 1], static_cast<std::uint32_t>(i));
  });
  revision = list.revision();
}

bool force_loop_threadable(const NeighborList& list, std::size_t particles) {
  return particles >= kThreadedParticles && list.rows() == particles;
}

int force_loop_threads(const NeighborList& list, std::size_t particles) {
  return force_loop_threadable(list, particles) ? threads_for_particles(particles) : 1;
}

namespace {

bool measures(const ForceLoopOptions& o) {
  return o.full_virial || o.elastic_energy || o.contact_count || o.records || o.pairs;
}

ForceSums dispatch_force_loop(Particles& p, NeighborList& list, const PeriodicCube& box,
                              const ContactParams& params, const ForceLoopOptions& options,
                              ForceWorkspace& workspace, const TeamSteps* steps) {
  const bool plastic = params.plastic();
  const bool friction = params.frictional();
  const bool measure = measures(options);
  ForceSums sums;
  // Measuring steps are rare: they always count the budget, other steps only when asked.
  auto run = [&]<bool Friction, bool Plastic>() {
    if (measure) return force_loop<Friction, Plastic, true, true>(p, list, box, params, options, workspace, steps);
    if (options.energy_budget)
      return force_loop<Friction, Plastic, false, true>(p, list, box, params, options, workspace, steps);
    return force_loop<Friction, Plastic, false, false>(p, list, box, params, options, workspace, steps);
  };
  if (friction && plastic) sums = run.template operator()<true, true>();
  else if (friction) sums = run.template operator()<true, false>();
  else if (plastic) sums = run.template operator()<false, true>();
  else sums = run.template operator()<false, false>();
  return sums;
}

}  // namespace

ForceSums compute_forces(Particles& p, NeighborList& list, const PeriodicCube& box,
                         const ContactParams& params, const ForceLoopOptions& options,
                         ForceWorkspace& workspace) {
  return dispatch_force_loop(p, list, box, params, options, workspace, nullptr);
}

void compute_forces_steps(Particles& p, NeighborList& list, const PeriodicCube& box, const ContactParams& params,
                          const ForceLoopOptions& options, ForceWorkspace& workspace, const TeamSteps& steps) {
  if (measures(options)) throw std::logic_error("compute_forces_steps: a measuring evaluation runs alone");
  dispatch_force_loop(p, list, box, params, options, workspace, &steps);
}

}  // namespace mm::sim
