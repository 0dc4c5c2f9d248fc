#pragma once
// Particles renumbered along a Morton (Z-order) curve of the box, so that particles close in
// space are close in memory: the force loop then reads its neighbours' x, v, radius from cache
// lines it has just used. The order is recomputed at neighbour rebuilds every `sort_every` steps
// (System); outputs keep the input order through Particles::home.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "sim/engine/particles.hpp"

namespace mm::sim {

// order[new] = old: the particles sorted by the Morton code of their position in [0, L)^3, on
// a grid of `cells` per side (a power of two up to 2^21). Ties keep their previous order.
std::vector<std::uint32_t> morton_order(const Particles& p, double box_length, std::uint32_t cells);

// For `parts` threads that take contiguous index ranges of the particles (the force loop's rows,
// about equal shares): within each range, the particles that a lower range reads as neighbours
// (pairs of the last build's list, in the numbering before `order`) move to the front, each
// group keeping its Morton order. Those are the particles whose state crosses between the cores
// every step; packed together they fill fewer cache lines. Any order gives the same physics.
void interface_first(std::vector<std::uint32_t>& order, const std::vector<std::uint32_t>& list_start,
                     const std::vector<std::uint32_t>& list_j, std::size_t parts);

// Cells per side of the Morton grid: about one particle diameter each, at least 2.
std::uint32_t morton_cells(double box_length, double mean_radius);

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
