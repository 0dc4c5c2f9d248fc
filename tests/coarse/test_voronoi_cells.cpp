// Power cells: partition of the box, lattices with known cells, small N, hidden points, refusals.
#include <gtest/gtest.h>

#include <numeric>

#include "coarse/voronoi/power_cells.hpp"
#include "voronoi_packings.hpp"

namespace mm::coarse {
namespace {

using testing::add_particle;
using testing::cube_snapshot;
using testing::random_packing;

double total(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

TEST(PowerCells, VolumesSumToTheBoxVolume) {
  const Snapshot s = random_packing(400, 0.55, 7);
  for (auto method : {PowerCellMethod::periodic, PowerCellMethod::images}) {
    const PowerCells c = compute_power_cells(s, method);
    EXPECT_NEAR(total(c.cell_volume) / s.box.volume(), 1.0, 1e-12) << c.method;
    for (double v : c.cell_volume) EXPECT_GE(v, 0.0);
  }
}

TEST(PowerCells, PeriodicAndImageMethodsAgreeParticleByParticle) {
  const Snapshot s = random_packing(300, 0.6, 11);
  const PowerCells a = compute_power_cells(s, PowerCellMethod::periodic);
  const PowerCells b = compute_power_cells(s, PowerCellMethod::images);
  EXPECT_EQ(a.method, "periodic 27-sheeted") << "300 particles leave orthoballs above L^2/64";
  EXPECT_EQ(b.method, "images");
  ASSERT_EQ(a.hidden, b.hidden);
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    EXPECT_NEAR(a.cell_volume[i], b.cell_volume[i], 1e-10 * a.cell_volume[i] + 1e-12) << i;
    EXPECT_EQ(a.neighbour_count[i], b.neighbour_count[i]) << i;
    EXPECT_NEAR(a.ball_volume_in_cell[i], b.ball_volume_in_cell[i], 1e-10) << i;
  }
}

TEST(PowerCells, SimpleCubicLatticeGivesEqualCubes) {
  const int n = 4;  // a lattice is maximally degenerate: CGAL's exact fallback makes it slow
  const double L = 6.0, a = L / n;
  Snapshot s = cube_snapshot(L);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) add_particle(s, Vec3(i, j, k) * a + Vec3::Constant(0.1), 0.5);
  for (auto method : {PowerCellMethod::periodic, PowerCellMethod::images}) {
    const PowerCells c = compute_power_cells(s, method);
    EXPECT_EQ(c.hidden, 0u);
    for (std::size_t i = 0; i < s.particles.size(); ++i) {
      EXPECT_NEAR(c.cell_volume[i], a * a * a, 1e-12) << c.method << " " << i;
      EXPECT_NEAR(c.local_volume_fraction[i], 4.0 / 3.0 * std::numbers::pi * 0.125 / (a * a * a), 1e-12);
    }
  }
}

// Layers of big (r1) and small (r2) spheres alternating along x on a cubic lattice of spacing a:
// the radical plane sits at t = (a^2 + r1^2 - r2^2) / (2a) from a big centre, the diagonal
// neighbours only touch the cell's edges, so the cells are boxes 2t x a x a and 2(a - t) x a x a.
TEST(PowerCells, AlternatingLayersOfTwoSizesGiveAnalyticSlabs) {
  const int n = 4;
  const double a = 1.0, r1 = 0.45, r2 = 0.3;
  Snapshot s = cube_snapshot(n * a);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) add_particle(s, Vec3(i, j, k) * a + Vec3(0.25, 0.5, 0.5), i % 2 ? r2 : r1);
  const double t = (a * a + r1 * r1 - r2 * r2) / (2 * a);
  for (auto method : {PowerCellMethod::periodic, PowerCellMethod::images}) {
    const PowerCells c = compute_power_cells(s, method);
    for (std::size_t p = 0; p < s.particles.size(); ++p) {
      const double expected = s.particles.radius[p] == r1 ? 2 * t * a * a : 2 * (a - t) * a * a;
      EXPECT_NEAR(c.cell_volume[p], expected, 1e-12) << c.method << " " << p;
    }
  }
}

TEST(PowerCells, OneParticleOwnsTheWholeBox) {
  Snapshot s = cube_snapshot(10.0);
  add_particle(s, Vec3(1.0, 2.0, 3.0), 1.0);
  const PowerCells p = compute_power_cells(s, PowerCellMethod::periodic);
  EXPECT_EQ(p.method, "periodic 27-sheeted");
  EXPECT_NEAR(p.cell_volume[0], 1000.0, 1e-9);
  // The cube's 6 faces, plus zero-area faces to edge and corner images that a triangulation of
  // this degenerate lattice cannot avoid.
  EXPECT_GE(p.neighbour_count[0], 6);
  const PowerCells i = compute_power_cells(s);
  EXPECT_EQ(i.method, "images");
  EXPECT_NEAR(i.cell_volume[0], 1000.0, 1e-9);
}

TEST(PowerCells, SmallParticleNumbersStayInTheBox) {
  for (int n : {2, 3, 10}) {
    const Snapshot s = random_packing(n, 0.002, 100 + n, 0.05, 0.15);  // r < L/8
    const PowerCells a = compute_power_cells(s, PowerCellMethod::periodic);
    const PowerCells b = compute_power_cells(s, PowerCellMethod::images);
    EXPECT_NEAR(total(a.cell_volume) / s.box.volume(), 1.0, 1e-12) << n << " " << a.method;
    EXPECT_NEAR(total(b.cell_volume) / s.box.volume(), 1.0, 1e-12) << n;
    for (int i = 0; i < n; ++i) EXPECT_NEAR(a.cell_volume[i], b.cell_volume[i], 1e-9 * s.box.volume()) << n;
  }
}

// A small sphere at the centre of six big ones whose radical planes all pass beyond its centre:
// the intersection of its half-spaces is empty.
TEST(PowerCells, HiddenParticleHasAnEmptyCell) {
  Snapshot s = cube_snapshot(10.0);
  const Vec3 centre = Vec3::Constant(5.0);
  add_particle(s, centre, 0.1);
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {-1.0, 1.0}) add_particle(s, centre + sign * Vec3::Unit(axis), 1.2);
  for (auto method : {PowerCellMethod::periodic, PowerCellMethod::images}) {
    const PowerCells c = compute_power_cells(s, method);
    EXPECT_EQ(c.hidden, 1u) << c.method;
    EXPECT_EQ(c.cell_volume[0], 0.0);
    EXPECT_EQ(c.neighbour_count[0], 0);
    EXPECT_TRUE(std::isnan(c.local_volume_fraction[0]));
    EXPECT_NEAR(total(c.cell_volume), 1000.0, 1e-9);
  }
}

TEST(PowerCells, LargeRadiiFallBackToImages) {
  Snapshot s = random_packing(20, 0.3, 5, 1.0, 1.5);  // L ~ 6.6: r > L/8 for some
  const PowerCells c = compute_power_cells(s);
  EXPECT_EQ(c.method, "images");
  EXPECT_NEAR(total(c.cell_volume) / s.box.volume(), 1.0, 1e-12);
  try {
    compute_power_cells(s, PowerCellMethod::periodic);
    FAIL() << "expected a refusal";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not below L/8"), std::string::npos) << e.what();
  }
}

TEST(PowerCells, OrthogonalBoxUsesImages) {
  Snapshot s = random_packing(200, 0.5, 3);
  s.box.hi.x() *= 1.7;
  for (auto& x : s.particles.position) x.x() *= 1.7;
  const PowerCells c = compute_power_cells(s);
  EXPECT_EQ(c.method, "images");
  EXPECT_NEAR(total(c.cell_volume) / s.box.volume(), 1.0, 1e-12);
  EXPECT_THROW(compute_power_cells(s, PowerCellMethod::periodic), std::runtime_error);
}

TEST(PowerCells, PositionsOutsideTheBoxAreWrapped) {
  Snapshot s = random_packing(100, 0.5, 9);
  const PowerCells ref = compute_power_cells(s);
  const Vec3 L = s.box.lengths();
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    s.particles.position[i] += Vec3(L.x() * (i % 3 - 1.0), -2.0 * L.y(), 3.0 * L.z());
  const PowerCells moved = compute_power_cells(s);
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    EXPECT_NEAR(moved.cell_volume[i], ref.cell_volume[i], 1e-9 * ref.cell_volume[i]);
}

TEST(PowerCells, RefusesWhatItCannotTessellate) {
  Snapshot s = random_packing(10, 0.3, 1);
  s.source = "frame.h5:3";
  Snapshot tri = s;
  tri.box.xy = 0.5;
  try {
    compute_power_cells(tri);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("frame.h5:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("triclinic"), std::string::npos) << e.what();
  }
  Snapshot wall = s;
  wall.box.periodic[2] = false;
  EXPECT_THROW(compute_power_cells(wall), std::runtime_error);
  Snapshot bad = s;
  bad.particles.radius[4] = -1.0;
  EXPECT_THROW(compute_power_cells(bad), std::runtime_error);
  Snapshot nan = s;
  nan.particles.position[2].y() = std::nan("");
  EXPECT_THROW(compute_power_cells(nan), std::runtime_error);
  Snapshot empty = cube_snapshot(3.0);
  EXPECT_THROW(compute_power_cells(empty), std::runtime_error);
  Snapshot missing = s;
  missing.particles.radius.pop_back();
  EXPECT_THROW(compute_power_cells(missing), std::runtime_error);
  Snapshot giant = s;
  giant.particles.radius[2] = 1e10;  // would need images to 1e10 box lengths
  EXPECT_THROW(compute_power_cells(giant), std::runtime_error);
  Snapshot needle = cube_snapshot(1.0);
  needle.box.hi.x() = 1e6;
  add_particle(needle, Vec3(5.0, 0.5, 0.5), 0.1);
  add_particle(needle, Vec3(9e5, 0.5, 0.5), 0.1);
  EXPECT_THROW(compute_power_cells(needle), std::runtime_error) << "bounded work, clear refusal";
  Snapshot twin = s;
  twin.particles.position[7] = twin.particles.position[3];
  try {
    compute_power_cells(twin);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("particles 3 and 7 have the same centre"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mm::coarse

namespace mm::coarse {
namespace {

// Large enough for CGAL's 1-sheeted covering (dummy-point start): the automatic choice.
TEST(PowerCells, LargePackingUsesThe1SheetedPeriodicTriangulation) {
  const Snapshot s = testing::random_packing(2500, 0.55, 17);
  const PowerCells a = compute_power_cells(s);
  const PowerCells b = compute_power_cells(s, PowerCellMethod::images);
  EXPECT_EQ(a.method, "periodic 1-sheeted");
  EXPECT_NEAR(std::accumulate(a.cell_volume.begin(), a.cell_volume.end(), 0.0) / s.box.volume(), 1.0, 1e-12);
  ASSERT_EQ(a.hidden, b.hidden);
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    EXPECT_NEAR(a.cell_volume[i], b.cell_volume[i], 1e-10 * a.cell_volume[i] + 1e-12) << i;
    EXPECT_EQ(a.neighbour_count[i], b.neighbour_count[i]) << i;
  }
}

}  // namespace
}  // namespace mm::coarse
