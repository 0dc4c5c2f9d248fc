#pragma once
// Runs a scene's protocol and writes DIR/observables.csv, DIR/trajectory.h5 (H5MD) and
// DIR/checkpoint.mmck (docs/checkpoints.md), or continues such a run from its checkpoint.
#include <cstdint>
#include <string>
#include <vector>

#include "sim/scene/scene.hpp"

namespace mm::sim {

struct RunOptions {
  std::string out_dir;
  bool overwrite = false;  // otherwise an existing run's results are never replaced
  bool progress = true;    // progress line on stderr
  bool resume = false;     // continue from DIR/checkpoint.mmck (bit-identical to an uninterrupted run)
  std::int64_t stop_at_step = 0;  // > 0: stop after this step as on SIGTERM (tests, scripts)
  // With threads: no timing decides how many run a step or how they cut the work, so that a
  // second run on as many threads repeats the pressure and energy sums to the last bit
  // (System::set_adaptive_threads). The trajectory is the same bit for bit either way.
  bool repeatable = false;
};

// One protocol phase as this call ran it (a resumed run: from its checkpoint on). The time is
// from the phase's first step to the end of its last, before the checkpoint at its end; a
// checkpoint_every inside it, or a stop by a signal, is in it.
struct PhaseSummary {
  std::size_t index = 0;  // in the scene's protocol
  std::string kind;
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
  std::size_t neighbor_builds = 0;
};

struct RunSummary {
  std::int64_t steps = 0;       // steps taken by this call
  std::int64_t final_step = 0;  // the system's step count at the end
  double wall_seconds = 0.0;
  double final_volume_fraction = 0.0;
  std::size_t neighbor_builds = 0;
  std::int64_t spatial_sorts = 0;  // renumberings of the particles in space (sort_every)
  // Of the steps that could run on threads (kThreadedParticles and more, OpenMP's threads > 1),
  // those that did and those that ran on one thread (System::thread_choice: its trials, and
  // where it found one thread faster), and the trials with the last one's mean steps.
  std::int64_t steps_on_threads = 0, steps_on_one_thread = 0, thread_trials = 0;
  double trial_seconds_on_threads = 0.0, trial_seconds_on_one = 0.0;
  bool interrupted = false;  // stopped by SIGINT/SIGTERM after writing a final snapshot
  std::int64_t resumed_from_step = -1;  // the checkpoint's step, or -1 for a fresh run
  std::size_t checkpoints = 0;          // checkpoints written, their total time, the last one's size
  double checkpoint_seconds = 0.0;
  std::size_t checkpoint_bytes = 0;
  // Per phase: a benchmark can time one phase after an untimed one, so that every size it
  // compares steps the same stretch of the protocol without the run's cold start.
  std::vector<PhaseSummary> phases;
};

RunSummary run_scene(const Scene& scene, const RunOptions& options);

// The time step the scene asks for, checked against the stability limit of the two smallest
// particles (checked_time_step, sim/scene/scene.hpp; refused above it unless force_dt).
double scene_time_step(const Scene& scene, double radius_min, double density);

}  // namespace mm::sim
