// The two-level neighbour list (NeighborList::configure with a candidate skin): the list filtered
// from the candidates holds exactly the pairs of a one-level list of its skin while the particles
// move and the box shrinks, the cells are searched again only when the candidates no longer hold,
// and a System with it follows the one-level trajectory bit for bit, on one thread and on two.
#include <gtest/gtest.h>

#include <cmath>
#include <omp.h>
#include <random>

#include "sim/engine/initial_packing.hpp"
#include "sim/engine/neighbor_list.hpp"
#include "random_state.hpp"
#include "sim/engine/system.hpp"

using namespace mm::sim;
using mm::sim::test::random_state;

namespace {

void wrap(double& v, double L) {
  v -= L * std::floor(v / L);
  if (v >= L) v = 0.0;
}

}  // namespace

TEST(TwoLevelList, HoldsTheOneLevelPairsWhileParticlesMoveAndTheBoxShrinks) {
  const int saved = omp_get_max_threads();
  for (int threads : {1, 2}) {  // 3000 particles: the filter splits its rows between threads
    SCOPED_TRACE(threads);
    omp_set_num_threads(threads);
    InitialState s = random_state(3000, 0.55, 4);
    Particles& p = s.particles;
    PeriodicCube box;
    box.length = s.box_length;
    NeighborList two, one;
    two.configure(0.1, true, 0.4);  // candidates hold while every particle stays within 0.15
    one.configure(0.1, true);
    std::mt19937 rng(8);
    // small moves (the candidates hold for a few of them), a shrink, and one move far beyond them
    const double moves[] = {0.0, 0.04, 0.04, 0.04, -0.99, 0.04, 0.04, 0.6, 0.04, 0.04, 0.04, 0.04};
    for (double move : moves) {
      if (move < 0.0) {  // affine shrink of the box by 1 %
        const double scale = -move;
        for (auto* c : {&p.x, &p.y, &p.z})
          for (double& v : *c) v *= scale;
        box.length *= scale;
      } else {
        std::uniform_real_distribution<double> kick(-move, move);
        for (auto* c : {&p.x, &p.y, &p.z})
          for (double& v : *c) {
            v += kick(rng);
            wrap(v, box.length);
          }
      }
      two.build(p, box);
      one.build(p, box);
      ASSERT_EQ(two.start, one.start) << "move " << move;
      ASSERT_EQ(two.j, one.j) << "move " << move;
    }
    ASSERT_GT(one.j.size(), 2 * p.size());  // a dense list, not a trivial one
    EXPECT_EQ(one.cell_builds(), one.builds());
    EXPECT_EQ(two.builds(), one.builds());
    EXPECT_LT(two.cell_builds(), two.builds() - 4);  // most builds filtered the candidates
    EXPECT_GE(two.cell_builds(), 3u);                // the first, and after the far move at least
  }
  omp_set_num_threads(saved);
}

TEST(TwoLevelList, RenumberingSearchesTheCellsAgain) {
  InitialState s = random_state(2500, 0.5, 6);
  const Particles& p = s.particles;
  PeriodicCube box;
  box.length = s.box_length;
  NeighborList two;
  two.configure(0.1, true, 0.4);
  two.build(p, box);
  two.build(p, box);
  EXPECT_EQ(two.cell_builds(), 1u);
  // Swap the two closest particles: each lands within the candidates' allowance of the other's
  // old place, so only the renumbering can tell that the candidates' rows are in the old numbering.
  std::size_t a = 0, b = 1;
  double closest = INFINITY;
  for (std::size_t u = 0; u < p.size(); ++u)
    for (std::uint32_t k = two.start[u]; k < two.start[u + 1]; ++k) {
      const std::size_t v = two.j[k];
      const double d = std::hypot(minimum_image(p.x[u] - p.x[v], box.length, 0.5 * box.length),
                                  minimum_image(p.y[u] - p.y[v], box.length, 0.5 * box.length),
                                  minimum_image(p.z[u] - p.z[v], box.length, 0.5 * box.length));
      if (d < closest) closest = d, a = u, b = v;
    }
  ASSERT_LT(closest, 0.15);  // within the allowance: ((2 a_max + 0.4) - (2 a_max + 0.1)) / 2
  std::vector<std::uint32_t> order(p.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::uint32_t>(i);
  std::swap(order[a], order[b]);
  Particles q = p;
  for (auto [to, from] : {std::pair{&q.x, &p.x}, {&q.y, &p.y}, {&q.z, &p.z}, {&q.radius, &p.radius}})
    for (std::size_t i = 0; i < order.size(); ++i) (*to)[i] = (*from)[order[i]];
  two.renumber(order);
  two.build(q, box);
  EXPECT_EQ(two.cell_builds(), 2u);
  NeighborList one;
  one.configure(0.1, true);
  one.build(q, box);
  EXPECT_EQ(two.start, one.start);
  EXPECT_EQ(two.j, one.j);
}

// The list's pairs do not depend on the candidates, so neither do the rebuilds, the sorts or the
// trajectory: positions, velocities, spins and forces equal a one-level run's bit for bit.
TEST(TwoLevelList, SystemFollowsTheOneLevelTrajectoryBitForBit) {
  ContactParams params;  // Table 1: plastic, frictional
  params.kc_over_k = 5.0;
  const int saved = omp_get_max_threads();
  struct Run {
    int threads;
    double candidate_skin;
  };
  const Run runs[] = {{1, 0.0}, {1, 0.4}, {2, 0.4}};
  std::vector<double> x[3], vx[3], wz[3], fx[3];
  std::size_t builds[3], cell_builds[3];
  std::int64_t sorts[3];
  for (int r = 0; r < 3; ++r) {
    omp_set_num_threads(runs[r].threads);
    InitialState init = random_state(2500, 0.6, 13);  // 2500: above the threading threshold
    System s(std::move(init.particles), init.box_length, params, 0.0037, 0.1, 40, runs[r].candidate_skin);
    s.set_strain_rate(-1e-3);
    for (int step = 0; step < 200; ++step) s.step(step % 50 == 49);
    x[r] = s.particles().x;
    vx[r] = s.particles().vx;
    wz[r] = s.particles().wz;
    fx[r] = s.particles().fx;
    builds[r] = s.neighbor_list().builds();
    cell_builds[r] = s.neighbor_list().cell_builds();
    sorts[r] = s.spatial_sorts();
  }
  omp_set_num_threads(saved);
  ASSERT_GT(builds[0], 5u);  // the list was rebuilt along the way, or this tests nothing
  EXPECT_GT(sorts[0], 1);
  EXPECT_LT(cell_builds[1], builds[1]);
  for (int r = 1; r < 3; ++r) {
    SCOPED_TRACE(r);
    EXPECT_EQ(builds[r], builds[0]);
    EXPECT_EQ(sorts[r], sorts[0]);
    EXPECT_EQ(x[r], x[0]);
    EXPECT_EQ(vx[r], vx[0]);
    EXPECT_EQ(wz[r], wz[0]);
    EXPECT_EQ(fx[r], fx[0]);
  }
}
