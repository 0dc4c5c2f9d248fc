#pragma once
// Runs a scene's protocol and writes DIR/observables.csv and DIR/trajectory.h5 (H5MD).
#include <string>

#include "sim/scene/scene.hpp"

namespace mm::sim {

struct RunOptions {
  std::string out_dir;
  bool overwrite = false;  // otherwise an existing run's results are never replaced
  bool progress = true;    // progress line on stderr
};

struct RunSummary {
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
  double final_volume_fraction = 0.0;
  std::size_t neighbor_builds = 0;
  bool interrupted = false;  // stopped by SIGINT/SIGTERM after writing a final snapshot
};

RunSummary run_scene(const Scene& scene, const RunOptions& options);

// The time step the scene asks for, checked against the stability limit of the two smallest
// particles (checked_time_step, sim/scene/scene.hpp; refused above it unless force_dt).
double scene_time_step(const Scene& scene, double radius_min, double density);

}  // namespace mm::sim
