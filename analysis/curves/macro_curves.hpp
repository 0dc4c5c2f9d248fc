#pragma once
// The paper's macroscopic curves from any trajectory: one row per frame with nu, the pressure
// (kinetic + contact, compressive-positive), P* = P/k* with k* = k/(2<a>), C, C4*, the
// rattler-corrected C and the fractions of particles by contact count; the same column names
// as the engine's observables.csv, so `micromacro jam` and `plot` read either.
//
// Inputs: our trajectory.h5 (its /observables series, written at every observables row, are used
// when present: far denser than its frames), any H5MD file, LAMMPS/LIGGGHTS dumps with their
// contact dumps, MercuryDPM .data/.fstat (coarse/io/trajectory_reader.hpp).
#include <limits>
#include <string>

#include "analysis/curves/csv_table.hpp"
#include "coarse/io/read_options.hpp"
#include "coarse/snapshot.hpp"

namespace mm::analysis {

struct MacroOptions {
  coarse::io::ReadOptions read;
  // Normal contact stiffness k of the P* scaling. NaN: P* is left NaN (give it, or fit `p`).
  double k = std::numeric_limits<double>::quiet_NaN();
  int min_contacts = 4;        // rattler threshold of the iterative correction
  bool use_observables = true;  // our H5MD: its /observables series instead of its frames
};

// One frame's row: "step,time,nu,..." values in the order of macro_curve_columns().
std::vector<double> macro_row(const coarse::Snapshot& s, const MacroOptions& o);
const std::vector<std::string>& macro_curve_columns();

// The whole curve as CSV text with a header (shortest round-trip numbers).
std::string macro_curve_csv(const std::string& path, const MacroOptions& o);

// A curve table from a CSV (read as is), or from any trajectory (macro_curve_csv).
CsvTable load_curve_table(const std::string& path, const MacroOptions& o);

}  // namespace mm::analysis
