#pragma once
// Figures are drawn by analysis/plot/mm_plot.py (Debian's python3-matplotlib); C++ calls it.
#include <string>
#include <vector>

namespace mm::analysis {

// Runs `python3 mm_plot.py <args...>`; throws with the script's exit status on failure.
void run_plot_script(const std::vector<std::string>& args);

}  // namespace mm::analysis
