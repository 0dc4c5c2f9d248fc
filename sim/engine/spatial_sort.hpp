#pragma once
// Particles renumbered by rows of cells of the box (z plane, then y row, then x), so that
// particles close in space are close in memory: the force loop then reads its neighbours' x, v,
// radius from cache lines it has used a few planes of cells before. The order is recomputed at
// neighbour rebuilds every `sort_every` steps (System); outputs keep the input order through
// Particles::home.
// Why rows of cells and not a Morton curve (the engine's order until the twenty-first round of
// docs/performance.md): every neighbour of a particle is then within about two planes of
// cells in memory, N^(2/3) particles (2e4 at N = 1e6, in the last-level cache). Along a Morton
// curve most neighbours are nearer, but those across the boundary of a large block of the curve
// are up to N/2 away, and beyond the last-level cache each of them is a line from DRAM per
// array: one thread's step at N = 1.25e5 cost 6-9 % more, and at 1e6 6-11 %.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "sim/engine/particles.hpp"
#include "sim/engine/sort_order.hpp"

namespace mm::sim {

// order[new] = old: the particles sorted by the cell of their position in [0, L)^3, on a grid
// of `cells` per side (up to 2^21): by z cell, then y, then x. Ties keep their previous order.
std::vector<std::uint32_t> cell_row_order(const Particles& p, double box_length, std::uint32_t cells);
// The same grid's cells along a Morton (Z-order) curve.
std::vector<std::uint32_t> morton_order(const Particles& p, double box_length, std::uint32_t cells);
std::vector<std::uint32_t> spatial_order(const Particles& p, double box_length, std::uint32_t cells, SortOrder order);

// For `parts` threads that take contiguous index ranges of the particles (the force loop's rows,
// about equal shares): within each range, the particles that a lower range reads as neighbours
// (pairs of the last build's list, in the numbering before `order`) move to the front, each
// group keeping its order. Those are the particles whose state crosses between the cores
// every step; packed together they fill fewer cache lines. Any order gives the same physics.
void interface_first(std::vector<std::uint32_t>& order, const std::vector<std::uint32_t>& list_start,
                     const std::vector<std::uint32_t>& list_j, std::size_t parts);

// Cells per side of the sort's grid: at most one mean particle diameter each (the power of two
// at or above the box's diameters per side), at least 2.
std::uint32_t sort_cells(double box_length, double mean_radius);

// Moves every per-particle array (including id and home) to the new order, order[new] = old.
void permute_particles(Particles& p, const std::vector<std::uint32_t>& order);

// One per-particle array to the new order (empty arrays stay empty); v keeps its memory (huge
// pages), scratch is reused between calls.
template <class T> void permute_array(std::vector<T>& v, const std::vector<std::uint32_t>& order,
                                      std::vector<T>& scratch) {
  if (v.empty()) return;
  scratch.resize(v.size());
  for (std::size_t i = 0; i < order.size(); ++i) scratch[i] = v[order[i]];
  std::copy(scratch.begin(), scratch.end(), v.begin());
}

}  // namespace mm::sim
