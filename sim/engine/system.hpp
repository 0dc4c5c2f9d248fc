#pragma once
// A periodic DEM system: particles, the cube they live in, the neighbour list with the contact
// history, and the integrator. One step (the order of LAMMPS `fix deform remap x` + `nve/sphere`,
// taken cyclically so that the state after a step is consistent):
//   1. affine deformation: L -> L exp(eps_rate dt), positions scaled; velocities are the
//      non-affine part and stay as they are;
//   2. half kick v += f/m dt/2 (and omega += tau/I dt/2);   3. drift x += v dt, wrap into the box;
//   4. forces at x(t+dt) with the half-step velocities (contacts + background damping);
//   5. half kick. It is deferred to the next step's 2., in the same arithmetic, unless the
//      velocities are looked at first (particles(), the energies, a checkpoint): one pass over
//      the particles less a step, and the same bits whenever and how often they are looked at.

#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/contact/contact_params.hpp"
#include "sim/engine/contact_forces.hpp"
#include "sim/engine/integrator_kernels.hpp"
#include "sim/engine/neighbor_list.hpp"
#include "sim/engine/particles.hpp"
#include "sim/engine/spatial_sort.hpp"
#include "sim/engine/thread_choice.hpp"

namespace mm::sim {

// A NaN or infinity in the state: the message names the step, the particle and its contacts.
struct NumericalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class System {
 public:
  // sort_every > 0: renumber the particles in space (spatial_sort.hpp) at the first neighbour
  // rebuild at least that many steps after the last renumbering, and before the first build.
  // candidate_skin > skin: a two-level neighbour list (NeighborList::configure), the same
  // trajectory as with one list of this skin, with fewer searches of the cells.
  // sort_order: how the renumbering orders them (spatial_sort.hpp).
  System(Particles particles, double box_length, const ContactParams& params, double dt,
         double skin, std::int64_t sort_every = 0, double candidate_skin = 0.0,
         SortOrder sort_order = SortOrder::cell_rows);

  // Advances one step at the current strain rate; `measure` also gathers the full virial, the
  // per-particle contact counts, (if records is set) the per-contact data and (if pairs is set)
  // the particles of each contact.
  void step(bool measure = false, std::vector<ContactRecord>* records = nullptr,
            ContactPairs* pairs = nullptr);
  // `count` unmeasured steps: the state of `count` calls of step(), bit for bit. On threads, a
  // run of them goes on in one parallel region (TeamSteps), without a region's ~2.5 us a step.
  void steps(std::int64_t count);

  void set_strain_rate(double eps_rate) { strain_rate_ = eps_rate; }  // d ln L / dt, < 0 compresses
  double strain_rate() const { return strain_rate_; }

  // The state at the end of the last step: this closes a deferred half kick (5. above). Call it
  // again after each step: a reference kept across step() sees half-step velocities.
  const Particles& particles() const {
    close_half_kick();
    return p_;
  }
  Particles& particles() {
    close_half_kick();
    return p_;
  }
  std::size_t particle_count() const { return p_.size(); }  // without closing the half kick
  const PeriodicCube& box() const { return box_; }
  const ContactParams& params() const { return params_; }
  const NeighborList& neighbor_list() const { return list_; }
  double dt() const { return dt_; }
  double time() const { return time_; }
  std::int64_t step_count() const { return step_; }
  std::int64_t spatial_sorts() const { return sorts_; }

  // Results of the last force evaluation.
  const ForceSums& last_sums() const { return sums_; }
  const std::vector<std::uint32_t>& contact_counts() const { return counts_; }
  double volume_fraction() const;
  double kinetic_energy() const;
  double rotational_energy() const;
  // Work done on the particles by the box deformation since the start (from the contact virial).
  double deformation_work() const { return deformation_work_; }
  // Energy dissipated since the start, summed term by term (ForceSums::dissipation): with
  // deformation_work() it closes the budget W = dE_kin + dE_rot + dE_elastic + dissipated.
  // NaN when the budget is off (set_energy_budget(false)).
  double dissipated_energy() const { return energy_budget_ ? dissipated_energy_ : std::nan(""); }
  // Off: the force loop skips the per-contact dissipation sums (5-10 % of a frictional step);
  // steps that measure still count theirs, but the running total is no longer complete.
  void set_energy_budget(bool on) { energy_budget_ = on; }
  // On (the default), timing decides two things: whether a step runs on the threads or on one
  // (thread_choice.hpp), and, from kBalancedParticles, where the threads' cut of the force loop's
  // rows falls (thread_split.hpp). The trajectory is the same bit for bit, but the pressure and
  // energy sums, added per thread, then vary at round-off from run to run. Off, the state alone
  // decides both, and those sums repeat exactly.
  void set_adaptive_threads(bool on) {
    workspace_.split.balance = on;
    thread_choice_.adaptive = on;
  }
  // The timing of threads against one thread, as of the last step.
  const ThreadChoice& thread_choice() const { return thread_choice_; }
  // Of the steps this System made, how many a TeamSteps region made (steps()); a diagnostic,
  // not kept in checkpoints
  std::int64_t steps_in_team_regions() const { return team_region_steps_; }
  // How the force loop's rows are cut between the threads, as of the last force evaluation; a
  // `share` set here (with `balance` off) holds from the next neighbour list on.
  const ThreadSplit& thread_split() const { return workspace_.split; }
  ThreadSplit& thread_split() { return workspace_.split; }

 private:
  friend class CheckpointAccess;  // sim/engine/checkpoint.cpp saves and restores the whole state

  // A step under way: whether it runs on one thread, its timing, its drift.
  struct StepStart {
    bool one_thread = false, timed = false;
    double started = 0.0;
    DriftStep drift{};
  };
  // The step's thread count and timing (thread_choice_), then 1.
  StepStart start_step();
  // 2.-4. of a started step, and its end (5. is left to the next drift).
  void advance(const StepStart& s, bool measure, std::vector<ContactRecord>* records, ContactPairs* pairs);
  void finish_step(const StepStart& s, bool measure);
  // Up to `count` unmeasured steps in one parallel region, while each finds the threads taking
  // it and the list holding; returns how many it made (at least one).
  std::int64_t team_steps(std::int64_t count);
  // 1., the box's affine deformation; returns the step's drift for what follows.
  DriftStep deform_box();
  // half kick (2.) and drift (3.) in one pass, which also starts 4.'s forces at the background
  // damping; returns the energy that drag dissipates in this step.
  double advance_positions(const DriftStep& drift);
  // Whether 2.-4. can run in the force loop's parallel region: threads take the step, no
  // rebuild is due, and there is a list to check the drift against. Then `check` is that check
  // and drag_sums_ has a slot per thread.
  bool drift_in_force_loop_ready(NeighborList::DisplacementCheck& check);
  // 2.-4. in the force loop's parallel region (DriftFirst), when drift_in_force_loop_ready;
  // false, and nothing done, when not.
  bool advance_in_force_loop(const DriftStep& drift, bool measure, std::vector<ContactRecord>* records,
                             ContactPairs* pairs);
  // The drift those threads run (into drag_sums_), and the drag energy from their sums; it keeps
  // references to its arguments.
  DriftFirst drift_first(const IntegratorArrays& arrays, const DriftStep& drift,
                         const NeighborList::DisplacementCheck& check);
  // 4., the forces. drag_started: the drift's drag energy, when the forces already hold the drag.
  // drift_first: the drift is still to do, by the force loop's threads.
  void evaluate_forces(bool measure, std::vector<ContactRecord>* records, ContactPairs* pairs,
                       std::optional<double> drag_started, bool one_thread = false,
                       const DriftFirst* drift_first = nullptr);
  // 5., the closing half kick, if the last step left it to the next drift. Const: it changes
  // how the state is stored, not the state.
  void close_half_kick() const;
  // Throws NumericalError if any particle's state is not finite.
  void check_finite() const;
  std::string describe_particle(std::size_t i) const;
  // Throws when the box is too small for the minimum image to see every contact.
  void check_box_size(double length) const;
  // Renumbers the particles in sort_order_ (spatial_sort.hpp); the contact history follows them.
  void sort_particles();

  mutable Particles p_;  // mutable for close_half_kick() only
  PeriodicCube box_;
  ContactParams params_;
  NeighborList list_;
  double dt_;
  double time_ = 0.0;
  std::int64_t step_ = 0;
  double strain_rate_ = 0.0;
  double particle_volume_ = 0.0;
  double smallest_box_ = 0.0;  // 2 (a1 + a2) of the two largest particles (2 a1 when N = 1)
  double deformation_work_ = 0.0;
  double dissipated_energy_ = 0.0;
  std::int64_t sort_every_ = 0, last_sort_step_ = 0, sorts_ = 0;
  SortOrder sort_order_ = SortOrder::cell_rows;
  double mean_radius_ = 0.0;
  bool threaded_ = false;      // OpenMP in the integrator's loops (force_loop_threads)
  bool border_packed_ = false; // the last renumbering packed the threads' border (interface_first)
  bool rebuild_due_ = false;   // set by advance_positions(): a particle moved beyond the skin
  bool energy_budget_ = true;
  mutable bool kick_pending_ = false;  // v and omega are half a kick short of the step's end
  ForceSums sums_;
  ForceWorkspace workspace_;
  ThreadChoice thread_choice_;
  std::vector<std::uint32_t> counts_;
  std::vector<DragSums> drag_sums_;  // per thread, of advance_in_force_loop's drift
  std::int64_t team_region_steps_ = 0;
};

}  // namespace mm::sim
