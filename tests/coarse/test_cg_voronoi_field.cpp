// The Voronoi-based local volume fraction field: power-cell volumes deposited like any other
// particle charge. The cells tile the box, so the field's charge integrates to the box volume and
// its box average is the global volume fraction, exactly.
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "coarse/fields/cg_fields.hpp"
#include "coarse/fields/cg_sources.hpp"
#include "coarse/fields/direct_deposit.hpp"
#include "coarse/fields/kernel.hpp"
#include "coarse/voronoi/power_cells.hpp"

namespace mm::coarse {
namespace {

Snapshot random_spheres(std::size_t n, double L, unsigned seed) {
  Snapshot s;
  s.source = "random spheres";
  s.box.hi = Vec3(L, L, L);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> x(0.0, L), a(0.5, 1.5);
  for (std::size_t k = 0; k < n; ++k) {
    s.particles.id.push_back(static_cast<std::int64_t>(k + 1));
    s.particles.position.emplace_back(x(rng), x(rng), x(rng));
    s.particles.radius.push_back(a(rng));
    s.particles.mass.push_back(1.0);
  }
  return s;
}

TEST(CgVoronoiField, CellChargeIntegratesToTheBoxAndItsAverageIsTheGlobalVolumeFraction) {
  const Snapshot s = random_spheres(600, 20.0, 3);  // nu about 0.39
  const PowerCells cells = compute_power_cells(s);
  CgSources src = make_cg_sources(s);
  set_cell_volumes(src, cells.cell_volume);
  const Kernel kernel = Kernel::with_width(KernelType::lucy, 1.0);
  FieldSums sums(GridSpec::for_box(s.box, {16, 16, 16}));
  deposit_direct(kernel, src, sums, {});
  const double V = s.box.volume();
  EXPECT_NEAR(sums.integral(field_sums::cell_volume), V, 1e-10 * V);
  const CgFields box = form_fields(box_average_sums(src));
  double particle_volume = 0.0;
  for (double a : s.particles.radius) particle_volume += 4.0 / 3.0 * std::numbers::pi * a * a * a;
  EXPECT_NEAR(box.get("voronoi_volume_fraction").values[0], particle_volume / V, 1e-12);
  // locally: finite and positive everywhere (every node sees some cell), and weighting it by the
  // cell-volume density gives back the global fraction
  const CgFields f = form_fields(sums);
  const auto& nu = f.get("voronoi_volume_fraction").values;
  const auto& cell = f.get("cell_volume_density").values;
  double weighted = 0.0, weight = 0.0;
  for (std::size_t i = 0; i < nu.size(); ++i) {
    ASSERT_TRUE(std::isfinite(nu[i]));
    ASSERT_GT(nu[i], 0.0);
    weighted += nu[i] * cell[i];
    weight += cell[i];
  }
  EXPECT_NEAR(weighted / weight, particle_volume / V, 1e-10);
}

TEST(CgVoronoiField, NoCellsNoVoronoiFields) {
  const Snapshot s = random_spheres(50, 8.0, 4);
  const CgFields box = form_fields(box_average_sums(make_cg_sources(s)));
  EXPECT_THROW(box.get("voronoi_volume_fraction"), std::exception);
}

TEST(CgVoronoiField, WrongNumberOfCellVolumesIsRefused) {
  const Snapshot s = random_spheres(50, 8.0, 5);
  CgSources src = make_cg_sources(s);
  EXPECT_THROW(set_cell_volumes(src, std::vector<double>(49, 1.0)), std::runtime_error);
}

}  // namespace
}  // namespace mm::coarse
