// The Verlet list against brute force: every pair closer than a_i + a_j + skin (minimum image),
// no other, rows sorted, for the cell-list path on one and on two threads and for the all-pairs
// path of small boxes; and the history moving with its pair at a rebuild.
#include <gtest/gtest.h>

#include <cmath>
#include <omp.h>
#include <random>
#include <vector>

#include "sim/engine/initial_packing.hpp"
#include "sim/engine/neighbor_list.hpp"
#include "random_state.hpp"

using namespace mm::sim;
using mm::sim::test::random_state;

namespace {

struct Csr {
  std::vector<std::uint32_t> start, j;
};

Csr brute_force(const Particles& p, double L, double skin) {
  Csr out;
  out.start.push_back(0);
  for (std::size_t a = 0; a < p.size(); ++a) {
    for (std::size_t b = a + 1; b < p.size(); ++b) {
      const double dx = minimum_image(p.x[a] - p.x[b], L, 0.5 * L);
      const double dy = minimum_image(p.y[a] - p.y[b], L, 0.5 * L);
      const double dz = minimum_image(p.z[a] - p.z[b], L, 0.5 * L);
      const double cut = p.radius[a] + p.radius[b] + skin;
      if (dx * dx + dy * dy + dz * dz < cut * cut) out.j.push_back(static_cast<std::uint32_t>(b));
    }
    out.start.push_back(static_cast<std::uint32_t>(out.j.size()));
  }
  return out;
}

}  // namespace

TEST(NeighborList, CellListGivesTheBruteForcePairsOnOneAndTwoThreads) {
  const InitialState s = random_state(3000, 0.6, 5);  // above the threading threshold of a rebuild
  PeriodicCube box;
  box.length = s.box_length;
  const double skin = 0.3;
  const Csr want = brute_force(s.particles, box.length, skin);
  ASSERT_GT(want.j.size(), 2 * s.particles.size());  // a dense list, not a trivial one
  const int saved = omp_get_max_threads();
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    NeighborList list;
    list.configure(skin, true);
    list.build(s.particles, box);
    EXPECT_EQ(list.start, want.start) << threads << " thread(s)";
    EXPECT_EQ(list.j, want.j) << threads << " thread(s)";
  }
  omp_set_num_threads(saved);
}

TEST(NeighborList, SmallBoxTakesAllPairsWithTheMinimumImage) {
  const InitialState s = random_state(40, 0.3, 2);  // L < 3 (2 a_max + skin): no distinct cells
  PeriodicCube box;
  box.length = s.box_length;
  NeighborList list;
  list.configure(0.3, true);
  list.build(s.particles, box);
  const Csr want = brute_force(s.particles, box.length, 0.3);
  EXPECT_EQ(list.start, want.start);
  EXPECT_EQ(list.j, want.j);
}

TEST(NeighborList, HistoryFollowsItsPairThroughARebuild) {
  InitialState s = random_state(2500, 0.5, 9);
  PeriodicCube box;
  box.length = s.box_length;
  NeighborList list;
  list.configure(0.3, true);
  list.build(s.particles, box);
  // Mark every pair's history with a function of the pair, then move the particles a little.
  auto mark = [](std::uint32_t a, std::uint32_t b) { return 1.0 + a + 1e-4 * b; };
  for (std::size_t a = 0; a + 1 < list.start.size(); ++a)
    for (std::uint32_t k = list.start[a]; k < list.start[a + 1]; ++k) {
      list.delta_max[k] = mark(static_cast<std::uint32_t>(a), list.j[k]);
      list.xi_x[k] = -list.delta_max[k];
    }
  const std::vector<std::uint32_t> old_start = list.start, old_j = list.j;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> kick(-0.1, 0.1);
  for (std::size_t a = 0; a < s.particles.size(); ++a)
    for (auto* c : {&s.particles.x, &s.particles.y, &s.particles.z}) {
      double& v = (*c)[a];
      v += kick(rng);
      v -= box.length * std::floor(v / box.length);
    }
  list.build(s.particles, box);
  std::size_t kept = 0, fresh = 0;
  for (std::size_t a = 0; a + 1 < list.start.size(); ++a)
    for (std::uint32_t k = list.start[a]; k < list.start[a + 1]; ++k) {
      const std::uint32_t b = list.j[k];
      const bool was_there = std::binary_search(old_j.begin() + old_start[a], old_j.begin() + old_start[a + 1], b);
      if (was_there) {
        ++kept;
        EXPECT_EQ(list.delta_max[k], mark(static_cast<std::uint32_t>(a), b));
        EXPECT_EQ(list.xi_x[k], -mark(static_cast<std::uint32_t>(a), b));
      } else {
        ++fresh;
        EXPECT_EQ(list.delta_max[k], 0.0);
        EXPECT_EQ(list.xi_x[k], 0.0);
      }
    }
  EXPECT_GT(kept, 1000u);
  EXPECT_GT(fresh, 10u);
}

// The rows each thread takes for an equal share of a list's entries: together every row once,
// in order, and each thread within a row's length of its share. Rows 10x longer at the start,
// as pairs across the periodic boundary make the first rows longer.
TEST(NeighborList, EachThreadTakesConsecutiveRowsForAnEqualShareOfTheEntries) {
  const std::size_t n = 1000;
  std::vector<std::uint32_t> start(n + 1, 0);
  for (std::size_t a = 0; a < n; ++a) start[a + 1] = start[a] + (a < 100 ? 30 : 3);
  for (int team : {1, 2, 3}) {
    std::vector<std::pair<std::size_t, std::size_t>> rows(team);
#pragma omp parallel num_threads(team)
    rows[omp_get_thread_num()] = this_threads_entries(start);
    SCOPED_TRACE(team);
    EXPECT_EQ(rows.front().first, 0u);
    EXPECT_EQ(rows.back().second, n);
    for (int t = 0; t < team; ++t) {
      if (t > 0) {
        EXPECT_EQ(rows[t].first, rows[t - 1].second);
      }
      const double entries = start[rows[t].second] - start[rows[t].first];
      EXPECT_NEAR(entries / start[n], 1.0 / team, 30.0 / start[n]);
    }
  }
}
