#pragma once
// Options shared by the analysis commands that accept a trajectory (curves, jam).
#include <CLI/CLI.hpp>
#include <limits>
#include <string>

#include "analysis/curves/macro_curves.hpp"

namespace mm::analysis {

struct TrajectoryOptionStrings {
  std::string format = "auto";
  MacroOptions macro;
  bool frames = false;  // our H5MD: use its frames, not its observables series
};

void add_trajectory_options(CLI::App& sub, TrajectoryOptionStrings& t);
MacroOptions macro_options(const TrajectoryOptionStrings& t);

}  // namespace mm::analysis
