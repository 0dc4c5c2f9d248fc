#pragma once
// The force loop: contact forces of every pair in the neighbour list, plus background damping.
// The contact law's terms are chosen at compile time: a frictionless scene runs a loop with no
// tangential spring and no torque, an elastic (k1 = k2hat) scene one with no plastic history.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "sim/contact/contact_params.hpp"
#include "sim/engine/contact_batch.hpp"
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
};

// The force loop (and the integrator) stay serial below kThreadedParticles (neighbor_list.hpp),
// and with fewer list entries per particle than this: in dilute states the work per step is too
// small for what threads cost each step (start-up, barriers, and every particle's state crossing
// between the cores: ~250 ns a cache line on the 2-core machines here). Measured there on the
// benchmark scene (docs/performance.md): its dilute squeeze (1.5 entries per particle) ran 1.2 x
// slower on 2 threads, its dense state (4.6) 1.2-1.8 x faster.
inline constexpr double kThreadedEntriesPerParticle = 3.0;

// How many threads the force loop (and with it the integrator) uses for this list: all of
// OpenMP's, or 1 below the thresholds above. Depends on the state, never on timing, so a run
// is as reproducible as with a fixed count.
int force_loop_threads(const NeighborList& list, std::size_t particles);

struct ForceLoopOptions {
  double dt = 0.0;
  bool full_virial = false;                       // whole tensor (else only its trace, cheaper)
  std::vector<std::uint32_t>* contact_count = nullptr;  // per-particle contact counts, if wanted
  std::vector<ContactRecord>* records = nullptr;  // per-contact data, if wanted
  bool elastic_energy = false;
  // Count the dissipation (ForceSums::dissipation, viscous_virial); off, a cheaper loop skips them.
  bool energy_budget = true;
  // Run the one-pass reference loop on ordinary steps too (tests and benchmarks compare the two).
  bool one_pass = false;
  // Called for each thread's share of the particles as soon as their forces are complete, by
  // that thread (the integrator's closing half kick): no separate parallel region to start.
  const std::function<void(std::int64_t begin, std::int64_t end)>* forces_done = nullptr;
};

// Per-thread scratch of the force loop, kept between steps so the loop never allocates.
struct ForceWorkspace {
  std::vector<double> buffer;          // (threads - 1) x (3 or 6) x N force/torque arrays, zero between steps
  std::vector<std::uint32_t> reach;    // per thread: its rows write no particle at or beyond this
  std::vector<double> damping_power;   // per thread
  std::vector<std::uint32_t> counts;   // threads x N contact counts
  std::vector<std::vector<ContactRecord>> records;
  std::vector<ContactBatch> batches;   // one per thread
};

// Sets forces (and torques) to the background damping and adds the contact forces. With OpenMP
// (OMP_NUM_THREADS) rows of the half list are split between threads; each but the last
// accumulates into its own arrays (the last one's rows touch only its own particles), reduced in
// a fixed order: results depend on the thread count only through the order of floating-point sums.
ForceSums compute_forces(Particles& p, NeighborList& list, const PeriodicCube& box,
                         const ContactParams& params, const ForceLoopOptions& options,
                         ForceWorkspace& workspace);

}  // namespace mm::sim
