#include "analysis/curves/branches.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>
#include <type_traits>

namespace mm::analysis {

Branch parse_branch(const std::string& text) {
  if (text == "compression") return Branch::compression;
  if (text == "decompression") return Branch::decompression;
  throw std::invalid_argument(
      fmt::format("branch `{}`: expected `compression` or `decompression`", text));
}

const char* branch_name(Branch b) {
  return b == Branch::compression ? "compression" : "decompression";
}

BranchSplit split_by_phase_kind(const std::vector<std::string>& kind) {
  BranchSplit split;
  split.method = "phase_kind";
  for (std::size_t i = 0; i < kind.size(); ++i) {
    if (kind[i] == "compress" || kind[i] == "compression") split.compression.push_back(i);
    if (kind[i] == "decompress" || kind[i] == "decompression") split.decompression.push_back(i);
  }
  return split;
}

BranchSplit split_by_direction(const std::vector<double>& nu, double tolerance) {
  BranchSplit split;
  split.method = "d(nu)";
  if (nu.size() < 2) return split;
  double scale = 0.0;
  for (double v : nu)
    if (std::isfinite(v)) scale = std::max(scale, std::abs(v));
  const double eps = tolerance * scale;
  for (std::size_t i = 0; i < nu.size(); ++i) {
    const double d = i == 0 ? nu[1] - nu[0] : nu[i] - nu[i - 1];
    if (!std::isfinite(d)) continue;
    if (d > eps) split.compression.push_back(i);
    if (d < -eps) split.decompression.push_back(i);
  }
  return split;
}

BranchSplit split_branches(const CsvTable& table, const std::string& nu, const std::string& kind) {
  if (table.has(kind) && !table.is_numeric(kind)) return split_by_phase_kind(table.text(kind));
  return split_by_direction(table.numbers(nu));
}

BranchSplit split_branches(const CsvTable& table, const std::vector<std::size_t>& rows,
                           const std::string& nu, const std::string& kind) {
  const auto pick = [&rows](const auto& column) {
    std::remove_cvref_t<decltype(column)> out;
    out.reserve(rows.size());
    for (std::size_t r : rows) out.push_back(column[r]);
    return out;
  };
  if (table.has(kind) && !table.is_numeric(kind)) return split_by_phase_kind(pick(table.text(kind)));
  return split_by_direction(pick(table.numbers(nu)));
}

std::vector<std::vector<std::size_t>> contiguous_runs(const std::vector<std::size_t>& rows) {
  std::vector<std::vector<std::size_t>> runs;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (i == 0 || rows[i] != rows[i - 1] + 1) runs.emplace_back();
    runs.back().push_back(rows[i]);
  }
  return runs;
}

}  // namespace mm::analysis
