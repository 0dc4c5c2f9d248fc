// Renumbering the particles in space (sim/engine/spatial_sort) is invisible in the physics: the
// contact history follows the particles, and outputs keep the input order.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <unordered_map>

#include "sim/engine/initial_packing.hpp"
#include "sim/engine/neighbor_list.hpp"
#include "sim/engine/spatial_sort.hpp"
#include "sim/engine/system.hpp"
#include "sim/io/snapshot_export.hpp"

using namespace mm::sim;

namespace {

InitialState packing(std::int64_t count, std::uint64_t seed) {
  ParticleSpec spec;
  spec.count = count;
  spec.initial_volume_fraction = 0.45;
  spec.seed = seed;
  return random_packing(spec, true);
}

ContactParams sticky_frictional_plastic() {
  ContactParams params;  // Table 1: plastic, frictional
  params.kc_over_k = 5.0;
  return params;
}

// Position of every id, minimum image against a reference, for comparing two runs.
std::unordered_map<std::int64_t, std::size_t> index_of_ids(const Particles& p) {
  std::unordered_map<std::int64_t, std::size_t> at;
  for (std::size_t i = 0; i < p.size(); ++i) at[p.id[i]] = i;
  return at;
}

void expect_a_permutation(const std::vector<std::uint32_t>& order) {
  std::vector<std::uint32_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::uint32_t> identity(order.size());
  std::iota(identity.begin(), identity.end(), 0u);
  EXPECT_EQ(sorted, identity);
}

}  // namespace

TEST(SpatialSort, CellRowOrderIsAPermutationSortedByPlaneRowAndCell) {
  InitialState init = packing(3000, 5);
  const double L = init.box_length;
  const std::uint32_t cells = sort_cells(L, 1.0);
  EXPECT_GE(cells, L / 2.0);
  const std::vector<std::uint32_t> order = cell_row_order(init.particles, L, cells);
  expect_a_permutation(order);
  const Particles& p = init.particles;
  auto cell = [&](double c) { return static_cast<long>(std::floor(c / L * cells)); };
  auto key = [&](std::size_t i) { return std::array<long, 3>{cell(p.z[i]), cell(p.y[i]), cell(p.x[i])}; };
  for (std::size_t k = 1; k < order.size(); ++k) ASSERT_LE(key(order[k - 1]), key(order[k])) << k;
}

// The order for many threads (`sort_order = "morton"`): cells along the Z-order curve.
TEST(SpatialSort, MortonOrderIsAPermutationSortedAlongTheCurve) {
  InitialState init = packing(3000, 5);
  const double L = init.box_length;
  const std::uint32_t cells = sort_cells(L, 1.0);
  const std::vector<std::uint32_t> order = morton_order(init.particles, L, cells);
  expect_a_permutation(order);
  const Particles& p = init.particles;
  auto cell = [&](double c) { return static_cast<std::uint64_t>(std::floor(c / L * cells)); };
  auto code = [&](std::size_t i) {  // interleaved bits: x lowest, z highest, level by level
    std::uint64_t c = 0;
    for (int b = 0; b < 21; ++b)
      c |= ((cell(p.x[i]) >> b & 1) << (3 * b)) | ((cell(p.y[i]) >> b & 1) << (3 * b + 1)) |
           ((cell(p.z[i]) >> b & 1) << (3 * b + 2));
    return c;
  };
  for (std::size_t k = 1; k < order.size(); ++k) ASSERT_LE(code(order[k - 1]), code(order[k])) << k;
  EXPECT_EQ(spatial_order(p, L, cells, SortOrder::morton), order);
  EXPECT_EQ(spatial_order(p, L, cells, SortOrder::cell_rows), cell_row_order(p, L, cells));
}

// What the order is for: a pair that can touch is at most a few planes of cells apart in memory
// (not up to N/2, as across the large blocks of a Morton curve), so beyond the last-level cache
// a neighbour's lines are still in it. Pairs across the periodic boundary in z are the exception.
TEST(SpatialSort, EveryNeighbourIsWithinAFewPlanesOfCellsInMemory) {
  InitialState init = packing(12000, 6);
  const double L = init.box_length;
  const Particles& p = init.particles;
  const std::uint32_t cells = sort_cells(L, 1.0);
  const std::vector<std::uint32_t> order = cell_row_order(p, L, cells);
  std::vector<std::size_t> position(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) position[order[k]] = k;
  const double reach = 2.0 * 1.5 + 0.1;  // 2 a_max + skin
  const double h = L / cells;
  const std::size_t planes = static_cast<std::size_t>(std::ceil(reach / h)) + 1;
  std::vector<std::size_t> in_plane(cells, 0);
  for (std::size_t i = 0; i < p.size(); ++i) ++in_plane[static_cast<std::size_t>(std::floor(p.z[i] / h))];
  const std::size_t widest = *std::max_element(in_plane.begin(), in_plane.end());
  std::size_t farthest = 0, pairs = 0;
  for (std::size_t a = 0; a < p.size(); ++a)
    for (std::size_t b = a + 1; b < p.size(); ++b) {
      const double dz = p.z[a] - p.z[b];
      if (std::abs(dz) > reach) continue;  // too far, or a pair across the boundary in z
      const double dx = minimum_image(p.x[a] - p.x[b], L, 0.5 * L), dy = minimum_image(p.y[a] - p.y[b], L, 0.5 * L);
      if (dx * dx + dy * dy + dz * dz > reach * reach) continue;
      ++pairs;
      farthest = std::max(farthest, position[a] > position[b] ? position[a] - position[b] : position[b] - position[a]);
    }
  ASSERT_GT(pairs, p.size());
  EXPECT_LE(farthest, (planes + 1) * widest);
  EXPECT_LT(farthest, p.size() / 8);
}

TEST(SpatialSort, PermutationMovesEveryArrayTogether) {
  InitialState init = packing(500, 9);
  Particles p = init.particles;
  p.set_input_order();
  const std::vector<std::uint32_t> order = cell_row_order(p, init.box_length, 8);
  permute_particles(p, order);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::size_t from = order[i];
    EXPECT_EQ(p.id[i], init.particles.id[from]);
    EXPECT_EQ(p.home[i], from);
    EXPECT_EQ(p.x[i], init.particles.x[from]);
    EXPECT_EQ(p.radius[i], init.particles.radius[from]);
    EXPECT_EQ(p.inv_inertia[i], init.particles.inv_inertia[from]);
  }
}

// Sorting at every neighbour rebuild (either order) against never: the same trajectory up to round-off, with
// friction (springs change sign when a pair's row owner changes), plasticity and adhesion.
TEST(SpatialSort, SortingAtEveryRebuildLeavesTheDynamicsUnchanged) {
  std::vector<Particles> final_state;
  std::vector<std::size_t> contacts;
  std::vector<double> pressure;
  std::vector<std::int64_t> sorts;
  for (const auto& [sort_every, order] : {std::pair{0, SortOrder::cell_rows}, std::pair{1, SortOrder::cell_rows},
                                          std::pair{1, SortOrder::morton}}) {
    InitialState init = packing(800, 3);
    System s(std::move(init.particles), init.box_length, sticky_frictional_plastic(), 0.0037, 0.3, sort_every, 0.0, order);
    s.set_strain_rate(-2e-3);
    for (int step = 0; step < 1500; ++step) s.step(step == 1499);
    final_state.push_back(s.particles());
    contacts.push_back(s.last_sums().contacts);
    pressure.push_back(s.last_sums().virial.trace());
    sorts.push_back(s.spatial_sorts());
  }
  EXPECT_EQ(sorts[0], 0);
  for (std::size_t run : {1, 2}) {
    EXPECT_GT(sorts[run], 10);  // the rebuilds happened, and each one renumbered
    EXPECT_EQ(contacts[0], contacts[run]);
    EXPECT_NEAR(pressure[run] / pressure[0], 1.0, 1e-8);
    const auto at = index_of_ids(final_state[run]);
    double worst = 0.0, worst_w = 0.0, w_scale = 0.0;
    const Particles &a = final_state[0], &b = final_state[run];
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::size_t k = at.at(a.id[i]);
      worst = std::max({worst, std::abs(a.x[i] - b.x[k]), std::abs(a.y[i] - b.y[k]), std::abs(a.z[i] - b.z[k])});
      worst_w = std::max(worst_w, std::abs(a.wx[i] - b.wx[k]) + std::abs(a.wy[i] - b.wy[k]) + std::abs(a.wz[i] - b.wz[k]));
      w_scale = std::max(w_scale, std::abs(a.wx[i]) + std::abs(a.wy[i]) + std::abs(a.wz[i]));
    }
    EXPECT_LT(worst, 1e-9) << run;
    EXPECT_LT(worst_w, 1e-6 * w_scale) << run;
  }
}

TEST(SpatialSort, SnapshotsListParticlesInTheInputOrder) {
  InitialState init = packing(600, 4);
  const std::vector<std::int64_t> ids = init.particles.id;
  const std::vector<double> radii = init.particles.radius;
  System s(std::move(init.particles), init.box_length, sticky_frictional_plastic(), 0.0037, 0.3, 1);
  for (int step = 0; step < 50; ++step) s.step();
  ASSERT_GT(s.spatial_sorts(), 0);
  ASSERT_NE(s.particles().id, ids);  // renumbered inside the engine
  std::vector<ContactRecord> records;
  s.step(true, &records);
  const mm::coarse::Snapshot snap = export_snapshot(s, &records, true);
  EXPECT_EQ(snap.particles.id, ids);
  EXPECT_EQ(snap.particles.radius, radii);
  const auto at = index_of_ids(s.particles());
  for (std::size_t r = 0; r < ids.size(); ++r) {
    const std::size_t i = at.at(ids[r]);
    EXPECT_EQ(snap.particles.position[r].x(), s.particles().x[i]);
    EXPECT_EQ(snap.particles.velocity[r].z(), s.particles().vz[i]);
  }
}

// Two threads' parts of 8 particles (old numbering 0..7, spatial order 7,6,...,0), drawn as the
// next list's row_split will: equal shares of the entries. The particles of the upper part that
// a lower-part particle lists as neighbour go first in their part, each group in its spatial
// order; the lower part is not touched by a pair inside it.
TEST(SpatialSort, InterfaceParticlesGoFirstInTheirThreadsPart) {
  std::vector<std::uint32_t> order = {7, 6, 5, 4, 3, 2, 1, 0};  // order[new] = old
  // Old list (rows in the old numbering, j > i): pairs (0,1), (0,6), (2,5), (4,7). In the new
  // numbering (7 - old) they are entries of rows 6, 1, 2 and 0: half of the 4 entries are in
  // rows 0-1, so the parts are {7, 6} and {5, 4, 3, 2, 1, 0} (equal numbers would be 4 and 4).
  // Across them: (0,6) and (4,7), whose upper sides are 0 and 4.
  const std::vector<std::uint32_t> start = {0, 2, 2, 3, 3, 4, 4, 4, 4};
  const std::vector<std::uint32_t> j = {1, 6, 5, 7};
  interface_first(order, start, j, 2);
  EXPECT_EQ(order, (std::vector<std::uint32_t>{7, 6, 4, 0, 5, 3, 2, 1}));
  // one part, or no list of this size: the order stays as it is
  std::vector<std::uint32_t> same = {7, 6, 5, 4, 3, 2, 1, 0};
  interface_first(same, start, j, 1);
  interface_first(same, {0, 0}, {}, 2);
  EXPECT_EQ(same, (std::vector<std::uint32_t>{7, 6, 5, 4, 3, 2, 1, 0}));
}

// NeighborList::renumber on a list made by hand: each entry with history reaches its pair's row
// and column in the new numbering (rows sorted by column), its spring turned where the pair's
// order flips, its plastic overlap and Coulomb state kept; entries without history are dropped.
// Twice in a row, so that the second works in the arrays the first left behind.
TEST(SpatialSort, RenumberingHandsEachContactsHistoryToItsPairInTheNewNumbering) {
  constexpr std::uint32_t n = 6;
  NeighborList list;
  list.configure(0.1, true);
  // old rows: 0: {1, 4, 5}, 1: {2}, 2: {3, 5}, 3: {}, 4: {5}, 5: {}
  list.start = {0, 3, 4, 6, 6, 7, 7};
  list.j = {1, 4, 5, 2, 3, 5, 5};
  const std::size_t e = list.j.size();
  list.delta_max.assign(e, 0.0);
  list.xi_x.assign(e, 0.0);
  list.xi_y.assign(e, 0.0);
  list.xi_z.assign(e, 0.0);
  list.sliding.assign(e, 0);
  // history on (0,4), (0,5), (1,2), (2,5), (4,5); (0,1) and (2,3) carry none
  for (std::uint32_t k : {1u, 2u, 3u, 5u, 6u}) {
    list.delta_max[k] = 0.01 * (k + 1);
    list.xi_x[k] = 1.0 + k;
    list.xi_y[k] = 10.0 + k;
    list.xi_z[k] = 100.0 + k;
    list.sliding[k] = k % 2;
  }
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> entry_of;  // old pair -> old entry
  for (std::uint32_t a = 0; a < n; ++a)
    for (std::uint32_t k = list.start[a]; k < list.start[a + 1]; ++k) entry_of[{a, list.j[k]}] = k;
  const NeighborList before = list;
  const std::vector<std::vector<std::uint32_t>> orders = {{5, 3, 1, 0, 4, 2}, {2, 0, 5, 4, 1, 3}};
  std::vector<std::uint32_t> old_of(n);  // the original index of each current particle
  std::iota(old_of.begin(), old_of.end(), 0u);
  for (const auto& order : orders) {  // order[new] = old
    list.renumber(order);
    std::vector<std::uint32_t> next(n);
    for (std::uint32_t i = 0; i < n; ++i) next[i] = old_of[order[i]];
    old_of = next;
    ASSERT_EQ(list.start.size(), n + 1u);
    ASSERT_EQ(list.start[n], 5u);  // the five entries with history
    for (const auto* v : {&list.delta_max, &list.xi_x, &list.xi_y, &list.xi_z}) EXPECT_EQ(v->size(), 5u);
    EXPECT_EQ(list.sliding.size(), 5u);
    for (std::uint32_t a = 0; a < n; ++a)
      for (std::uint32_t k = list.start[a]; k < list.start[a + 1]; ++k) {
        const std::uint32_t b = list.j[k];
        EXPECT_GT(b, a);
        if (k > list.start[a]) {
          EXPECT_LT(list.j[k - 1], b);
        }
        const std::uint32_t u = old_of[a], v = old_of[b];
        const std::uint32_t o = entry_of.at({std::min(u, v), std::max(u, v)});
        const double sign = u < v ? 1.0 : -1.0;  // the row's particle was the old row's
        EXPECT_EQ(list.delta_max[k], before.delta_max[o]);
        EXPECT_EQ(list.xi_x[k], sign * before.xi_x[o]);
        EXPECT_EQ(list.xi_y[k], sign * before.xi_y[o]);
        EXPECT_EQ(list.xi_z[k], sign * before.xi_z[o]);
        EXPECT_EQ(list.sliding[k], before.sliding[o]);
      }
  }
}
