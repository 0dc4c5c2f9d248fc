#pragma once
// The force loop: contact forces of every pair in the neighbour list, plus background damping.
// The contact law's terms are chosen at compile time: a frictionless scene runs a loop with no
// tangential spring and no torque, an elastic (k1 = k2hat) scene one with no plastic history.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "sim/contact/contact_params.hpp"
#include "sim/engine/contact_batch.hpp"
#include "sim/engine/team_barrier.hpp"
#include "sim/engine/thread_split.hpp"
#include "sim/engine/neighbor_list.hpp"
#include "sim/engine/particles.hpp"

namespace mm::sim {

// One contact as written to trajectories (all quantities for the pair i < j).
struct ContactRecord {
  std::uint32_t i, j;
  double branch[3];       // x_i - x_j, minimum image
  double force_n[3];      // normal force on i by j
  double force_t[3];      // tangential force on i by j
  double overlap, delta_max;
};

// The particles of each contact, in two arrays (what the coordination measures read): 8 bytes
// a contact where a ContactRecord takes 96, so the observables of a dense 1e6-particle run
// need ~30 MB, not ~400 (records are made only for snapshots that write the contacts).
struct ContactPairs {
  std::vector<std::uint32_t> i, j;
  std::size_t size() const { return i.size(); }
  void clear() {
    i.clear();
    j.clear();
  }
};

// Sums the force loop gives for free, for the observables.
struct ForceSums {
  Eigen::Matrix3d virial = Eigen::Matrix3d::Zero();  // sum f_i (x) (x_i - x_j): compressive-positive
  std::size_t contacts = 0;
  double elastic_energy = 0.0;
  // Energy the step dissipates, always counted: dashpots (gamma v^2 dt, with the half-step
  // velocities the forces use), background damping, plastic history moves, Coulomb slip.
  double dissipation = 0.0;
  // Trace of the normal dashpots' virial, sum (-gamma_n v_n) r: the affine deformation works
  // against the dashpots too (they see only the non-affine velocity), and that work is dissipated.
  double viscous_virial = 0.0;
  // ForceLoopOptions::drift_first found a particle too far for the list: no contact was added,
  // and the sums above are zero. The caller rebuilds the list and evaluates again.
  bool list_outdated = false;
};

// The step's drift, run by the force loop's threads in its own parallel region rather than in a
// region before it. libgomp's region costs ~2 us on these VMs (a futex system call at its start
// and at its end), and a step of the benchmark's dilute squeeze ~65 us on two threads
// (docs/performance.md, twenty-third round). Each thread drifts the particles of its rows, which
// starts their forces at the drag, then the threads meet: the loop goes on unless one of them
// moved too far for the list.
struct DriftFirst {
  // particles [begin, end) on thread t; true when one of them moved too far for the list
  std::function<bool(std::int64_t begin, std::int64_t end, int t)> drift;
  // once every thread has drifted: the energy the drag dissipates in the step
  std::function<double()> drag_energy;
};

// The force loop (and the integrator) stay serial below kThreadedParticles (neighbor_list.hpp).
// Until the twenty-second round also below 3 list entries per particle: in the dilute states
// threads did not pay on these 2-vCPU machines. Since ThreadChoice (thread_choice.hpp) times
// threads against one thread in every state, that rule only kept them from the states where
// they do pay: the benchmark scene's squeeze (mostly a gas, about 1.5 entries per particle and a
// rebuild every 13 steps) took 2.28-2.34 s on two threads against 2.61-2.79 s with the rule,
// when the host placed the vCPUs well; where it did not, the timing keeps such steps on one
// thread (docs/performance.md, twenty-second round).

// How many threads the force loop (and with it the integrator) can use for this list: all of
// OpenMP's, or 1 below the threshold above. Depends on the state only; whether they then do is
// System's ThreadChoice (thread_choice.hpp), unless `run --repeatable`.
int force_loop_threads(const NeighborList& list, std::size_t particles);
// Whether the state is one for threads (the threshold above), whatever their number.
bool force_loop_threadable(const NeighborList& list, std::size_t particles);

// The spatial sort packs the particles at the border between this many equal shares of the rows
// (interface_first), for any thread count: 2, the cores of the machines this was measured on.
// Other counts give the same results, with more deferred contributions (thread_split.hpp).
inline constexpr std::size_t kInterfaceParts = 2;

struct ForceLoopOptions {
  double dt = 0.0;
  bool full_virial = false;                       // whole tensor (else only its trace, cheaper)
  std::vector<std::uint32_t>* contact_count = nullptr;  // per-particle contact counts, if wanted
  std::vector<ContactRecord>* records = nullptr;  // per-contact data, if wanted
  ContactPairs* pairs = nullptr;                  // the particles of each contact, if wanted
  bool elastic_energy = false;
  // Count the dissipation (ForceSums::dissipation, viscous_virial); off, a cheaper loop skips them.
  bool energy_budget = true;
  // Run the one-pass reference loop on ordinary steps too (tests and benchmarks compare the two).
  bool one_pass = false;
  // Whether the batched loop's pass 1 prefetches the neighbours' state; unset, from
  // kPrefetchParticles (contact_batch.hpp). Tests set it to check that path on small systems.
  std::optional<bool> prefetch;
  // Set: the forces and torques already hold the background drag -gamma v (the drift wrote it,
  // drift_particles), which dissipates this energy in the step; the loop adds the contacts only.
  std::optional<double> drag_started;
  // Set: the loop's threads run this drift first, and the drag it starts replaces drag_started.
  const DriftFirst* drift_first = nullptr;
  // One thread whatever the state allows (System's ThreadChoice found threads slower): the same
  // forces, bit for bit.
  bool one_thread = false;
};

// The row of each entry of the half list (row[k] = i for k in [start[i], start[i + 1])), derived
// once per list: the batched loop's pass 1 runs over entries, not rows.
struct EntryRows {
  std::uint64_t revision = 0;  // of the list it was derived from (NeighborList::revision)
  std::vector<std::uint32_t> row;
  // On `threads` threads, each filling consecutive rows (at a rebuild of a dilute state on two
  // threads this ran on the master alone, 1.7 % of the samples, twenty-second round).
  void update(const NeighborList& list, int threads = 1);
};

// Scratch of the force loop (per thread, and what is derived from the list), kept between steps
// so the loop never allocates.
struct ForceWorkspace {
  EntryRows entry_rows;                // shared by the threads
  ThreadSplit split;                   // which thread adds to each particle first
  std::vector<std::vector<DeferredAdd>> deferred;  // per thread, what it adds after the lower ones
  std::vector<double> damping_power;   // per thread
  std::vector<std::uint32_t> counts;   // threads x N contact counts
  std::vector<std::vector<ContactRecord>> records;
  std::vector<ContactPairs> pairs;
  std::vector<ContactBatch> batches;   // one per thread
  TeamBarrier barrier;                 // between the drift, the direct and the deferred adds
  std::vector<std::uint8_t> moved_far; // per thread, what its drift_first found
};

// Sets forces (and torques) to the background damping and adds the contact forces. With OpenMP
// (OMP_NUM_THREADS) rows of the half list are split between threads, and each particle's
// contributions are added in the order one thread adds them (thread_split.hpp): forces, torques
// and so the trajectory do not depend on the thread count, bit for bit. The step's sums
// (ForceSums) are summed per thread, so they do, at round-off.
ForceSums compute_forces(Particles& p, NeighborList& list, const PeriodicCube& box,
                         const ContactParams& params, const ForceLoopOptions& options,
                         ForceWorkspace& workspace);

// Several unmeasured evaluations in one parallel region, each after the caller's own part of
// its step (System::steps). libgomp's region costs ~2.5 us a step on these VMs (a futex system
// call at its start and at its end, team_barrier.hpp), two TeamBarriers ~0.2-0.4 us. Both
// functions run on thread 0 while the rest of the team waits.
struct TeamSteps {
  std::function<bool()> begin;                // before an evaluation: false ends the steps there
  std::function<bool(const ForceSums&)> end;  // after it, with its sums: false ends them
};

// compute_forces again and again, as `steps` says, with the same options (which measure
// nothing). Each evaluation's forces and sums are those compute_forces gives, bit for bit.
void compute_forces_steps(Particles& p, NeighborList& list, const PeriodicCube& box, const ContactParams& params,
                          const ForceLoopOptions& options, ForceWorkspace& workspace, const TeamSteps& steps);

}  // namespace mm::sim
