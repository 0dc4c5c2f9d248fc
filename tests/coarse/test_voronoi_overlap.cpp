// Overlap-corrected volume fraction: the ball inside its own power cell is the ball minus the caps
// beyond the radical planes, because the radical plane of two overlapping spheres contains their
// intersection circle.
#include <gtest/gtest.h>

#include <numbers>

#include "coarse/voronoi/power_cells.hpp"
#include "coarse/voronoi/power_geometry.hpp"
#include "voronoi_packings.hpp"

namespace mm::coarse {
namespace {

constexpr double pi = std::numbers::pi;
double ball(double r) { return 4.0 / 3.0 * pi * r * r * r; }

// Volume of the lens common to two balls (r1, r2) at distance d (the textbook formula).
double lens(double r1, double r2, double d) {
  const double s = r1 + r2 - d;
  return pi * s * s * (d * d + 2 * d * r2 - 3 * r2 * r2 + 2 * d * r1 + 6 * r1 * r2 - 3 * r1 * r1) / (12 * d);
}

TEST(OverlapCorrection, TwoOverlappingSpheresLoseTheirCapsOfTheLens) {
  const double r1 = 1.0, r2 = 0.7, d = 1.4, L = 12.0;
  Snapshot s = testing::cube_snapshot(L);
  testing::add_particle(s, Vec3(5.0, 6.0, 6.0), r1);
  testing::add_particle(s, Vec3(5.0 + d, 6.0, 6.0), r2);
  // Caps cut by the radical plane x = t1 from centre 1: heights h_k = r_k - t_k.
  const double t1 = (d * d + r1 * r1 - r2 * r2) / (2 * d), t2 = d - t1;
  const double h1 = r1 - t1, h2 = r2 - t2;
  const double cap1 = pi * h1 * h1 * (3 * r1 - h1) / 3, cap2 = pi * h2 * h2 * (3 * r2 - h2) / 3;
  EXPECT_NEAR(cap1 + cap2, lens(r1, r2, d), 1e-14) << "the plane splits the lens into the two caps";
  for (auto method : {PowerCellMethod::periodic, PowerCellMethod::images}) {
    const PowerCells c = compute_power_cells(s, method);
    EXPECT_NEAR(c.ball_volume_in_cell[0], ball(r1) - cap1, 1e-13) << c.method;
    EXPECT_NEAR(c.ball_volume_in_cell[1], ball(r2) - cap2, 1e-13);
    EXPECT_NEAR(c.ball_volume_in_cell[0] + c.ball_volume_in_cell[1], ball(r1) + ball(r2) - lens(r1, r2, d), 1e-13)
        << "the balls inside their cells make up the union";
    EXPECT_NEAR(c.overlap_corrected_volume_fraction[0], (ball(r1) - cap1) / c.cell_volume[0], 1e-15);
    EXPECT_NEAR(c.local_volume_fraction[1], ball(r2) / c.cell_volume[1], 1e-15);
    EXPECT_EQ(c.overlap_correction_inexact, 0u);
    EXPECT_NEAR(c.cell_volume[0] + c.cell_volume[1], L * L * L, 1e-10);
  }
}

TEST(OverlapCorrection, SeparatedSpheresKeepTheirWholeVolume) {
  const Snapshot s = testing::random_packing(50, 0.01, 4, 0.2, 0.3);
  const PowerCells c = compute_power_cells(s);
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    // At nu = 0.01 a few pairs may still overlap; the others keep the full ball.
    if (c.ball_volume_in_cell[i] != ball(s.particles.radius[i])) continue;
    EXPECT_DOUBLE_EQ(c.overlap_corrected_volume_fraction[i], c.local_volume_fraction[i]);
  }
}

TEST(OverlapCorrection, CapFormulaLimits) {
  EXPECT_DOUBLE_EQ(power::cap_volume(1.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(power::cap_volume(1.0, 0.0), ball(1.0) / 2);
  EXPECT_DOUBLE_EQ(power::cap_volume(1.0, -1.5), ball(1.0));
  EXPECT_DOUBLE_EQ(power::cap_volume(2.0, 3.0), 0.0);
}

TEST(OverlapCorrection, IntersectingCapsAreDetected) {
  using power::RadicalPlane;
  const RadicalPlane x{Vec3::UnitX(), 0.5}, y{Vec3::UnitY(), 0.5}, minus_x{-Vec3::UnitX(), 0.5};
  EXPECT_TRUE(power::caps_intersect(1.0, x, y));     // (0.5, 0.5, 0) lies inside the unit ball
  EXPECT_FALSE(power::caps_intersect(0.7, x, y));    // sqrt(0.5) > 0.7
  EXPECT_FALSE(power::caps_intersect(1.0, x, minus_x));
  const RadicalPlane tilted{Vec3(1, 1, 0).normalized(), 0.9};
  EXPECT_TRUE(power::caps_intersect(1.0, x, tilted));
  EXPECT_FALSE(power::caps_intersect(0.85, x, tilted));
}

// Three spheres overlapping about a common region: the caps of the middle one overlap, which is
// reported instead of silently double-subtracting.
TEST(OverlapCorrection, TripleOverlapIsFlagged) {
  Snapshot s = testing::cube_snapshot(12.0);
  testing::add_particle(s, Vec3(6.0, 6.0, 6.0), 1.0);
  testing::add_particle(s, Vec3(7.2, 6.0, 6.0), 1.0);
  testing::add_particle(s, Vec3(6.0, 7.2, 6.0), 1.0);
  const PowerCells c = compute_power_cells(s);
  EXPECT_GE(c.overlap_correction_inexact, 1u);
}

}  // namespace
}  // namespace mm::coarse
