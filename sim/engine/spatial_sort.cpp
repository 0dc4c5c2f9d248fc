#include "sim/engine/spatial_sort.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "sim/engine/neighbor_list.hpp"

namespace mm::sim {

namespace {

// Spreads the low 21 bits of v to every third bit of a 64-bit word.
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

// order[new] = old, by each particle's code of its cell (ties keep their previous order).
template <class Code>
std::vector<std::uint32_t> order_by_cell(const Particles& p, double box_length, std::uint32_t cells, Code code_of) {
  const std::size_t n = p.size();
  const double scale = cells / box_length;
  const double last = static_cast<double>(cells - 1);
  auto cell = [&](double c) {
    const double k = std::floor(c * scale);
    // NaN (a broken input the engine reports later) goes to cell 0: no undefined conversion.
    return static_cast<std::uint64_t>(k >= 0.0 ? (k <= last ? k : last) : 0.0);
  };
  std::vector<std::uint64_t> code(n);
  for (std::size_t i = 0; i < n; ++i) code[i] = code_of(cell(p.x[i]), cell(p.y[i]), cell(p.z[i]));
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return code[a] < code[b]; });
  return order;
}

}  // namespace

std::uint32_t sort_cells(double box_length, double mean_radius) {
  const double per_side = mean_radius > 0.0 ? box_length / (2.0 * mean_radius) : 2.0;
  std::uint32_t cells = 2;
  while (cells < (1u << 21) && cells < per_side) cells *= 2;
  return cells;
}

std::vector<std::uint32_t> cell_row_order(const Particles& p, double box_length, std::uint32_t cells) {
  const std::uint64_t c = cells;
  return order_by_cell(p, box_length, cells,
                       [c](std::uint64_t x, std::uint64_t y, std::uint64_t z) { return (z * c + y) * c + x; });
}

std::vector<std::uint32_t> morton_order(const Particles& p, double box_length, std::uint32_t cells) {
  return order_by_cell(p, box_length, cells, [](std::uint64_t x, std::uint64_t y, std::uint64_t z) {
    return spread_bits(x) | spread_bits(y) << 1 | spread_bits(z) << 2;
  });
}

std::vector<std::uint32_t> spatial_order(const Particles& p, double box_length, std::uint32_t cells, SortOrder order) {
  return order == SortOrder::morton ? morton_order(p, box_length, cells) : cell_row_order(p, box_length, cells);
}

void interface_first(std::vector<std::uint32_t>& order, const std::vector<std::uint32_t>& list_start,
                     const std::vector<std::uint32_t>& list_j, std::size_t parts) {
  const std::size_t n = order.size();
  if (parts < 2 || n < parts || list_start.size() != n + 1) return;
  // The parts as the next list's row_split will draw them: equal shares of the entries, each
  // pair an entry of the row of its lower index in the new numbering. (Moving particles within
  // a part, as below, keeps every part's share.) Equal numbers of particles are not that: rows
  // are longer at the start, where pairs across the periodic boundary are entries.
  std::vector<std::uint32_t> position(n);
  for (std::size_t k = 0; k < n; ++k) position[order[k]] = static_cast<std::uint32_t>(k);
  std::vector<std::uint32_t> new_start(n + 1, 0);  // row starts of the list in the new numbering
  for (std::size_t a = 0; a < n; ++a)
    for (std::uint32_t e = list_start[a]; e < list_start[a + 1]; ++e)
      ++new_start[std::min(position[a], position[list_j[e]]) + 1];
  for (std::size_t k = 0; k < n; ++k) new_start[k + 1] += new_start[k];
  std::vector<std::size_t> split(parts + 1, n);  // first position of each part
  split[0] = 0;
  for (std::size_t part = 1; part < parts; ++part)
    split[part] = first_row_at_share(new_start, static_cast<double>(part) / static_cast<double>(parts));
  std::vector<std::uint32_t> part_of(n);  // by the numbering before `order`
  for (std::size_t t = 0; t < parts; ++t)
    for (std::size_t k = split[t]; k < split[t + 1]; ++k) part_of[order[k]] = static_cast<std::uint32_t>(t);
  std::vector<std::uint8_t> read_across(n, 0);
  for (std::size_t a = 0; a < n; ++a)
    for (std::uint32_t e = list_start[a]; e < list_start[a + 1]; ++e) {
      const std::uint32_t b = list_j[e];
      if (part_of[a] != part_of[b]) read_across[part_of[a] > part_of[b] ? a : b] = 1;  // the upper one
    }
  std::vector<std::uint32_t> sorted;
  sorted.reserve(n);
  for (std::size_t t = 0; t < parts; ++t) {
    const std::size_t begin = split[t], end = split[t + 1];
    for (std::size_t k = begin; k < end; ++k)
      if (read_across[order[k]]) sorted.push_back(order[k]);
    for (std::size_t k = begin; k < end; ++k)
      if (!read_across[order[k]]) sorted.push_back(order[k]);
  }
  order.swap(sorted);
}

void permute_particles(Particles& p, const std::vector<std::uint32_t>& order) {
  std::vector<double> scratch;
  for (const auto& [name, v] : Particles::double_arrays(p)) permute_array(*v, order, scratch);
  std::vector<std::int64_t> id_scratch;
  permute_array(p.id, order, id_scratch);
  std::vector<std::uint32_t> home_scratch;
  permute_array(p.home, order, home_scratch);
}

}  // namespace mm::sim
