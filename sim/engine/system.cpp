#include "sim/engine/system.hpp"

#include <cmath>
#include <exception>
#include <fmt/format.h>
#include <numbers>
#include <omp.h>
#include <stdexcept>
#include <utility>

#include "sim/engine/huge_pages.hpp"
#include "sim/engine/integrator_kernels.hpp"
#include "sim/engine/spatial_sort.hpp"

namespace mm::sim {

namespace {

// This thread's particles: the rows it takes in the force loop (which also closes the step with
// their half kick), so that it integrates (writes) the particles whose state it reads most.
// Without a list (not built yet), an equal share.
std::pair<std::int64_t, std::int64_t> thread_share(const NeighborList& list, const ThreadSplit& split,
                                                   std::int64_t n) {
  const std::int64_t t = omp_get_thread_num(), threads = omp_get_num_threads();
  if (list.rows() != static_cast<std::size_t>(n)) {
    const auto [begin, end] = this_threads_share(static_cast<std::size_t>(n));
    return {static_cast<std::int64_t>(begin), static_cast<std::int64_t>(end)};
  }
  if (split.holds_for(list, static_cast<int>(threads)))
    return {static_cast<std::int64_t>(split.rows_at[t]), static_cast<std::int64_t>(split.rows_at[t + 1])};
  const auto equal_split = [&](std::int64_t part) {
    return static_cast<std::int64_t>(list.row_split(static_cast<std::size_t>(part), static_cast<std::size_t>(threads)));
  };
  return {equal_split(t), equal_split(t + 1)};
}

}  // namespace

System::System(Particles particles, double box_length, const ContactParams& params, double dt,
               double skin, std::int64_t sort_every, double candidate_skin, SortOrder sort_order)
    : p_(std::move(particles)), params_(params), dt_(dt), sort_every_(sort_every), sort_order_(sort_order) {
  box_.length = box_length;
  const bool rotation = params_.frictional();
  if (rotation != p_.has_rotation()) {
    // Frictional scenes need rotation; frictionless ones do not carry it.
    const std::size_t n = p_.size();
    for (auto* v : {&p_.wx, &p_.wy, &p_.wz, &p_.tx, &p_.ty, &p_.tz, &p_.inv_inertia})
      v->assign(rotation ? n : 0, 0.0);
  }
  p_.set_inverse_masses();  // derived from mass and radius, whatever the caller filled in
  for (const auto& [name, v] : Particles::double_arrays(p_)) back_with_huge_pages(*v, v->size());
  if (p_.home.size() != p_.size()) p_.set_input_order();
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const double a = p_.radius[i];
    particle_volume_ += 4.0 / 3.0 * std::numbers::pi * a * a * a;
    // wrap into [0, L)
    for (auto* c : {&p_.x, &p_.y, &p_.z}) {
      double& v = (*c)[i];
      v -= box_.length * std::floor(v / box_.length);
      if (v >= box_.length) v = 0.0;
    }
  }
  double a1 = 0.0, a2 = 0.0;  // the two largest radii
  for (double a : p_.radius) {
    if (a > a1) a2 = std::exchange(a1, a);
    else a2 = std::max(a2, a);
  }
  smallest_box_ = p_.size() == 1 ? 2.0 * a1 : 2.0 * (a1 + a2);
  check_box_size(box_.length);
  list_.configure(skin, rotation, candidate_skin);
  for (double a : p_.radius) mean_radius_ += a / static_cast<double>(p_.size());
  if (sort_every_ > 0) sort_particles();
  list_.build(p_, box_);
  evaluate_forces(true, nullptr, nullptr, std::nullopt);
  // No time has passed: the first evaluation sets the plastic history of the initial overlaps
  // (virgin loading from zero), which is part of the initial state, not energy dissipated by the
  // run. Counting it put ~1.4 % of a run's dissipation into e_budget_error at step 0.
  dissipated_energy_ = 0.0;
}

double System::volume_fraction() const { return particle_volume_ / box_.volume(); }

double System::kinetic_energy() const {
  close_half_kick();
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i)
    e += p_.mass[i] * (p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i]);
  return 0.5 * e;
}

double System::rotational_energy() const {
  if (!p_.has_rotation()) return 0.0;
  close_half_kick();
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i)
    e += (p_.wx[i] * p_.wx[i] + p_.wy[i] * p_.wy[i] + p_.wz[i] * p_.wz[i]) / p_.inv_inertia[i];
  return 0.5 * e;
}

// Step 1: the box shrinks or grows by its strain rate (the particles follow in the drift).
DriftStep System::deform_box() {
  double s = 1.0;
  if (strain_rate_ != 0.0) {
    s = std::exp(strain_rate_ * dt_);
    check_box_size(box_.length * s);  // before anything moves: the state stays the last good one
    // Work on the contacts by the affine motion: each branch vector l changes by l*(s-1), so the
    // springs receive -sum f . l (s - 1), with the virial of the last force evaluation.
    deformation_work_ -= sums_.virial.trace() * (s - 1.0);
    dissipated_energy_ -= sums_.viscous_virial * (s - 1.0);  // the part done on the dashpots
    box_.length *= s;
  }
  const DriftStep drift{s, dt_, box_.length, params_.gamma_b(), params_.gamma_br(), kick_pending_};
  kick_pending_ = false;
  return drift;
}

// Steps 1-3 of the step in one pass over the particles (affine scaling, half kick, drift), which
// also checks whether the neighbour list still holds: each particle sees the same operations in
// the same order as in separate passes, so results are bit-identical, with one sweep of memory
// and, with threads, one parallel region instead of four (advance_in_force_loop: none of its own).
double System::advance_positions(const DriftStep& drift) {
  const std::int64_t n = static_cast<std::int64_t>(p_.size());
  const NeighborList::DisplacementCheck check = list_.displacement_check(p_.size(), box_);
  // No list yet (or the box shrank past the skin): rebuilt anyway, nothing to check against.
  const NeighborList::DisplacementCheck* against = check.rebuild_anyway ? nullptr : &check;
  const IntegratorArrays arrays(p_);
  bool moved_far = check.rebuild_anyway;
  double v2 = 0.0, w2 = 0.0;
  if (threaded_) {
    // Each thread starts the drag of the particles it drifts; the region's end orders that
    // before any contact is added, so each particle's sum is the one of one thread.
#pragma omp parallel reduction(|| : moved_far) reduction(+ : v2, w2)
    {
      const auto [begin, end] = thread_share(list_, workspace_.split, n);
      DragSums drag;
      if (drift_particles(arrays, drift, against, begin, end, drag)) moved_far = true;
      v2 += drag.v2;
      w2 += drag.w2;
    }
  } else {
    DragSums drag;
    moved_far = drift_particles(arrays, drift, against, 0, n, drag) || moved_far;
    v2 = drag.v2;
    w2 = drag.w2;
  }
  rebuild_due_ = moved_far;
  return DragSums{v2, w2}.dissipated(drift);
}

bool System::drift_in_force_loop_ready(NeighborList::DisplacementCheck& check) {
  const std::size_t n = p_.size();
  if (!threaded_ || rebuild_due_) return false;
  check = list_.displacement_check(n, box_);
  if (check.rebuild_anyway) return false;
  drag_sums_.assign(static_cast<std::size_t>(force_loop_threads(list_, n)), DragSums{});
  return true;
}

bool System::advance_in_force_loop(const DriftStep& drift, bool measure, std::vector<ContactRecord>* records,
                                   ContactPairs* pairs) {
  NeighborList::DisplacementCheck check;
  if (!drift_in_force_loop_ready(check)) return false;
  const IntegratorArrays arrays(p_);
  const DriftFirst first = drift_first(arrays, drift, check);
  evaluate_forces(measure, records, pairs, std::nullopt, false, &first);
  return true;
}

DriftFirst System::drift_first(const IntegratorArrays& arrays, const DriftStep& drift,
                               const NeighborList::DisplacementCheck& check) {
  DriftFirst first;
  first.drift = [this, &arrays, &drift, &check](std::int64_t begin, std::int64_t end, int t) {
    DragSums drag;
    const bool far = drift_particles(arrays, drift, &check, begin, end, drag);
    drag_sums_[static_cast<std::size_t>(t)] = drag;
    return far;
  };
  first.drag_energy = [this, &drift] {
    // in thread order from zero, as advance_positions' reduction adds two threads' sums
    DragSums all;
    for (const DragSums& d : drag_sums_) {
      all.v2 += d.v2;
      all.w2 += d.w2;
    }
    return all.dissipated(drift);
  };
  return first;
}

void System::close_half_kick() const {
  if (!kick_pending_) return;
  const IntegratorArrays arrays(p_);
  const std::int64_t n = static_cast<std::int64_t>(p_.size());
  if (threaded_) {
    // each thread the particles it drifts, as in advance_positions (any split gives these bits)
#pragma omp parallel
    {
      const auto [begin, end] = thread_share(list_, workspace_.split, n);
      half_kick_particles(arrays, dt_, begin, end);
    }
  } else {
    half_kick_particles(arrays, dt_, 0, n);
  }
  kick_pending_ = false;
}

void System::check_box_size(double length) const {
  if (!(length >= smallest_box_))
    throw std::runtime_error(fmt::format(
        "at step {} the periodic box length {:.6g} is below {:.6g} = 2 (a_i + a_j) of the two largest "
        "particles: the minimum image would miss contacts (too few particles for this volume "
        "fraction, {:.4g})", step_, length, smallest_box_, particle_volume_ / (length * length * length)));
}

std::string System::describe_particle(std::size_t i) const {
  std::string s = fmt::format("particle id {} (index {}): x = ({}, {}, {}), v = ({}, {}, {}), f = ({}, {}, {}), radius {}",
                              p_.id[i], i, p_.x[i], p_.y[i], p_.z[i], p_.vx[i], p_.vy[i], p_.vz[i],
                              p_.fx[i], p_.fy[i], p_.fz[i], p_.radius[i]);
  // its contacts, as the list and the history hold them
  const double L = box_.length;
  for (std::size_t a = 0; a + 1 < list_.start.size(); ++a)
    for (std::uint32_t k = list_.start[a]; k < list_.start[a + 1]; ++k) {
      const std::size_t b = list_.j[k];
      if (a != i && b != i) continue;
      const std::size_t other = a == i ? b : a;
      double d2 = 0.0;
      for (const auto* c : {&p_.x, &p_.y, &p_.z}) {
        const double d = minimum_image((*c)[i] - (*c)[other], L, 0.5 * L);
        d2 += d * d;
      }
      const double overlap = p_.radius[i] + p_.radius[other] - std::sqrt(d2);
      if (!(overlap <= 0.0))
        s += fmt::format("\n  contact with id {}: overlap {}, delta_max {}", p_.id[other], overlap,
                         list_.delta_max.empty() ? 0.0 : list_.delta_max[k]);
    }
  return s;
}

void System::check_finite() const {
  const auto finite_at = [&](std::size_t i) {
    return std::isfinite(p_.x[i] + p_.y[i] + p_.z[i] + p_.vx[i] + p_.vy[i] + p_.vz[i] + p_.fx[i] + p_.fy[i] + p_.fz[i]);
  };
  const auto finite = [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
      if (!finite_at(i)) return false;
    return true;
  };
  if (threaded_) {
    // Each thread its own particles, as it drifts them: reading the others' would pull their
    // lines across the vCPUs at every rebuild (docs/performance.md, twenty-third round).
    bool all_finite = true;
    const std::int64_t n = static_cast<std::int64_t>(p_.size());
#pragma omp parallel reduction(&& : all_finite)
    {
      const auto [begin, end] = thread_share(list_, workspace_.split, n);
      all_finite = finite(static_cast<std::size_t>(begin), static_cast<std::size_t>(end));
    }
    if (all_finite) return;
  } else if (finite(0, p_.size())) {
    return;
  }
  // Something is not finite: find the first, and say where.
  for (std::size_t i = 0; i < p_.size(); ++i)
    if (!finite_at(i))
      throw NumericalError(fmt::format("non-finite state at step {} (time {}): {}", step_, time_,
                                       describe_particle(i)));
}

void System::sort_particles() {
  std::vector<std::uint32_t> order = spatial_order(p_, box_.length, sort_cells(box_.length, mean_radius_), sort_order_);
  // Whenever threads could take the state, whatever their number: the numbering, and with it
  // the order of every sum, is then the same for any thread count (thread_split.hpp).
  const bool packed = force_loop_threadable(list_, p_.size());
  if (packed) interface_first(order, list_.start, list_.j, kInterfaceParts);
  if (packed && !border_packed_) thread_choice_.border_packed();
  border_packed_ = packed;
  permute_particles(p_, order);
  list_.renumber(order);
  if (counts_.size() == order.size()) {
    std::vector<std::uint32_t> scratch;
    permute_array(counts_, order, scratch);
  }
  last_sort_step_ = step_;
  ++sorts_;
}

void System::evaluate_forces(bool measure, std::vector<ContactRecord>* records, ContactPairs* pairs,
                             std::optional<double> drag_started, bool one_thread, const DriftFirst* drift_first) {
  if (rebuild_due_) {
    check_finite();  // a NaN position always triggers a rebuild; stop here, before it spreads
    // Also as soon as the state is one for threads and the numbering has no packed border yet:
    // until then the border is spread over twice the lines (167 a array against 75 at N = 5000),
    // and a run that starts dense would wait sort_every steps for it.
    const bool pack_border = !border_packed_ && force_loop_threadable(list_, p_.size());
    if (sort_every_ > 0 && (step_ - last_sort_step_ >= sort_every_ || pack_border)) sort_particles();
    list_.set_one_thread(one_thread);
    list_.build(p_, box_);
    rebuild_due_ = false;
  }
  ForceLoopOptions o;
  o.dt = dt_;
  o.full_virial = measure;
  o.contact_count = measure ? &counts_ : nullptr;
  o.records = records;
  o.pairs = pairs;
  o.elastic_energy = measure;
  o.energy_budget = energy_budget_;
  o.drag_started = drag_started;
  o.one_thread = one_thread;
  o.drift_first = drift_first;
  sums_ = compute_forces(p_, list_, box_, params_, o, workspace_);
  if (sums_.list_outdated) {
    // The drift has moved every particle and started its forces at the drag, as
    // advance_positions would have: rebuild, then the contacts.
    rebuild_due_ = true;
    evaluate_forces(measure, records, pairs, drift_first->drag_energy(), one_thread);
    return;
  }
  dissipated_energy_ += sums_.dissipation;
  if (measure && !std::isfinite(sums_.virial.sum() + sums_.elastic_energy)) check_finite();
}

System::StepStart System::start_step() {
  const std::size_t n = p_.size();
  // Threads can run the list builds, the force loop and the integrator from kThreadedParticles
  // (force_loop_threads); the timing then decides whether they do (thread_choice.hpp).
  const double entries_per_particle =
      list_.rows() == n && n > 0 ? static_cast<double>(list_.start[n]) / static_cast<double>(n) : 0.0;
  StepStart s;
  s.one_thread = thread_choice_.threads(threads_for_particles(n), entries_per_particle) == 1;
  threaded_ = !s.one_thread && force_loop_threads(list_, n) > 1;
  s.timed = thread_choice_.timing();
  s.started = s.timed ? omp_get_wtime() : 0.0;
  s.drift = deform_box();
  return s;
}

void System::advance(const StepStart& s, bool measure, std::vector<ContactRecord>* records, ContactPairs* pairs) {
  if (advance_in_force_loop(s.drift, measure, records, pairs)) return;
  const double drag_energy = advance_positions(s.drift);
  evaluate_forces(measure, records, pairs, drag_energy, s.one_thread);
}

void System::finish_step(const StepStart& s, bool measure) {
  kick_pending_ = true;  // step 5, left to the next drift unless the state is looked at first
  time_ += dt_;
  ++step_;
  thread_choice_.step_done(s.timed ? omp_get_wtime() - s.started : 0.0, !measure);
}

void System::step(bool measure, std::vector<ContactRecord>* records, ContactPairs* pairs) {
  const StepStart s = start_step();
  advance(s, measure, records, pairs);
  finish_step(s, measure);
}

void System::steps(std::int64_t count) {
  while (count > 0) {
    // After a step on the threads the next ones most likely are too; the first that is not (one
    // thread, a rebuild) ends the region, and the rest go on as step() would make them.
    if (count > 1 && threaded_ && !rebuild_due_) {
      count -= team_steps(count);
    } else {
      step();
      --count;
    }
  }
}

std::int64_t System::team_steps(std::int64_t count) {
  const IntegratorArrays arrays(p_);  // no renumbering before the region ends
  StepStart s;
  NeighborList::DisplacementCheck check;
  bool under_way = false;  // s is started and not finished: the team declined it, or its drift went too far
  bool outdated = false;
  std::exception_ptr error;  // nothing may leave a parallel region by an exception
  std::int64_t done = 0;
  const DriftFirst first = drift_first(arrays, s.drift, check);  // of the step under way: s, check
  ForceLoopOptions o;
  o.dt = dt_;
  o.energy_budget = energy_budget_;
  o.drift_first = &first;
  TeamSteps team;
  team.begin = [&] {
    if (done == count) return false;
    try {
      s = start_step();
    } catch (...) {
      error = std::current_exception();  // a box too small: thrown before anything moved
      return false;
    }
    under_way = true;
    return drift_in_force_loop_ready(check);
  };
  team.end = [&](const ForceSums& sums) {
    if (sums.list_outdated) {
      outdated = true;
      return false;
    }
    sums_ = sums;
    dissipated_energy_ += sums_.dissipation;
    finish_step(s, false);
    under_way = false;
    ++done;
    ++team_region_steps_;
    return true;
  };
  compute_forces_steps(p_, list_, box_, params_, o, workspace_, team);
  if (error) std::rethrow_exception(error);
  if (under_way) {
    if (outdated) {
      // drifted, and its forces started at the drag: rebuild, then the contacts (evaluate_forces)
      rebuild_due_ = true;
      evaluate_forces(false, nullptr, nullptr, first.drag_energy(), false);
    } else {
      advance(s, false, nullptr, nullptr);
    }
    finish_step(s, false);
    ++done;
  }
  return done;
}

}  // namespace mm::sim
