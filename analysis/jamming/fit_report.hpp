#pragma once
// FIT.json (every estimator of phi_J, failed ones included) and the terminal's one-line summaries.
// The fields are documented in docs/jamming-analysis.md.
#include <string>

#include "analysis/jamming/jam_analysis.hpp"

namespace mm::analysis {

std::string fit_report_json(const JamReport& report);
// Writes fit_report_json to `path` (through a temporary file, renamed when complete).
void write_fit_report(const JamReport& report, const std::string& path);

// e.g. "phi_J = 0.6512 +- 0.0008 (pressure fit, 143 points, window 0.652-0.75, ...)".
std::string summary_line(const JammingEstimate& e);

}  // namespace mm::analysis
