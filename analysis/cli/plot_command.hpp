#pragma once
#include <CLI/CLI.hpp>

namespace mm::analysis {
// `micromacro plot`: the paper's figures from run outputs (analysis/plot/mm_plot.py).
void add_plot_command(CLI::App& app);
}
