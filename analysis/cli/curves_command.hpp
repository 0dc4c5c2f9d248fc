#pragma once
#include <CLI/CLI.hpp>

namespace mm::analysis {
// `micromacro curves`: the paper's macroscopic curves (nu, P*, C, C4*, rattler-free C, fractions)
// of any trajectory, one CSV row per frame (analysis/curves/macro_curves.hpp).
void add_curves_command(CLI::App& app);
}
