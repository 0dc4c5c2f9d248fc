#pragma once
// Compression and decompression branches of a macroscopic curve nu(row).
//
// With a `phase_kind` column (observables.csv: compress / relax / decompress), a row belongs to
// the branch its phase names. Without it, the direction of nu decides: a row belongs to
// compression when nu grew since the previous row, to decompression when it fell, and to
// neither when nu did not change (a relax phase at constant volume); the first row takes the
// direction of the step after it.
#include <cstddef>
#include <string>
#include <vector>

#include "analysis/curves/csv_table.hpp"

namespace mm::analysis {

enum class Branch { compression, decompression };

Branch parse_branch(const std::string& text);  // "compression" / "decompression"
const char* branch_name(Branch b);

struct BranchSplit {
  std::vector<std::size_t> compression, decompression;  // row indices, in file order
  std::string method;                                    // "phase_kind" or "d(nu)"
  const std::vector<std::size_t>& rows(Branch b) const {
    return b == Branch::compression ? compression : decompression;
  }
};

// By phase kind: "compress" / "decompress" (also "compression" / "decompression"); others ignored.
BranchSplit split_by_phase_kind(const std::vector<std::string>& kind);
// By the sign of d(nu); |d(nu)| <= tolerance * max|nu| counts as constant (relax).
BranchSplit split_by_direction(const std::vector<double>& nu, double tolerance = 1e-12);
// phase_kind when the table has that text column, otherwise d(nu) on column `nu`.
BranchSplit split_branches(const CsvTable& table, const std::string& nu = "nu",
                           const std::string& kind = "phase_kind");
// The same on the table rows `rows` only, as if the others were not there (the indices returned
// are positions in `rows`): rows with a non-finite nu are left out this way, so that d(nu) across
// one does not drop its neighbour as well and cut the branch in two.
BranchSplit split_branches(const CsvTable& table, const std::vector<std::size_t>& rows,
                           const std::string& nu = "nu", const std::string& kind = "phase_kind");

// Contiguous runs of row indices (a cyclic protocol gives several runs per branch).
std::vector<std::vector<std::size_t>> contiguous_runs(const std::vector<std::size_t>& rows);

}  // namespace mm::analysis
