#pragma once
// `micromacro jam` as a library call: a CSV of named columns -> one branch of the curve ->
// every requested estimator of phi_J -> FIT.json (analysis/jamming/fit_report.hpp).
#include <optional>
#include <string>
#include <vector>

#include "analysis/curves/branches.hpp"
#include "analysis/curves/csv_table.hpp"
#include "analysis/curves/macro_curves.hpp"
#include "analysis/jamming/jamming_estimate.hpp"

namespace mm::analysis {

struct JamOptions {
  std::string input;                 // any CSV with named columns (observables.csv), or a trajectory
  MacroOptions curves;               // how a trajectory becomes a curve (analysis/curves/macro_curves.hpp)
  std::string out;                   // FIT.json; empty: write nothing
  std::string phi_column = "nu";     // volume fraction
  std::string p_column = "p_star";   // P* = P/k*
  std::string c_column = "c4_star";  // coordination used by the coordination and joint fits
  std::string kind_column = "phase_kind";
  std::string phase_column = "phase";
  Branch branch = Branch::compression;
  std::string method = "all";        // onset | pressure | coordination | joint | all
  std::optional<long> phase;         // use only the rows of this phase index
  bool all_segments = false;         // use every segment of the branch (default: the widest)
  OnsetOptions onset;
  FitOptions fit;
};

struct JamReport {
  JamOptions options;
  std::string split_method;  // how the branch was found: "phase_kind" or "d(nu)"
  int rows = 0;              // rows of the branch used (finite nu and P*)
  int segments = 0;          // phases (or contiguous runs) on the branch
  std::string selection;     // which rows were used, e.g. "phase 2 (the widest nu range of 2 ...)"
  double nu_min = kNaN, nu_max = kNaN;
  std::vector<JammingEstimate> estimates;
};

// The branch's (nu, P*, C) sorted by nu; fills the branch fields of `report`.
JammingCurve branch_curve(const CsvTable& table, const JamOptions& options, JamReport& report);

// The estimators `method` asks for (the onset is always computed: it seeds the fits' windows).
std::vector<JammingEstimate> estimate_jamming(const JammingCurve& curve, const std::string& method,
                                              const OnsetOptions& onset, const FitOptions& fit);

// Reads options.input, estimates, writes options.out (when set); throws on bad input.
JamReport run_jam(const JamOptions& options);

}  // namespace mm::analysis
