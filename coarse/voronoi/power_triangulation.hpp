#pragma once
// The two ways of building the regular triangulation with CGAL (the only CGAL user is
// power_triangulation.cpp). Positions are already wrapped into [0, L) per axis.

#include <string>
#include <vector>

#include "coarse/voronoi/power_geometry.hpp"

namespace mm::coarse::power {

struct PeriodicPoints {
  std::vector<Vec3> position;  // each coordinate in [0, L_a)
  std::vector<double> radius;
  Vec3 length;                 // box lengths
};

// Below this many particles the periodic path is not tried in automatic mode (see the .cpp).
inline constexpr std::size_t kLargePointSet = 2000;

// CGAL Periodic_3_regular_triangulation_3. Preconditions (checked by the caller): cubic box,
// 0 <= r^2 < L^2/64. Returns "1-sheeted" or "27-sheeted" (the covering CGAL ended in), or ""
// without touching `sums` when the result would be 27-sheeted and accept_27_sheets is false.
std::string triangulate_periodic(const PeriodicPoints& points, CellSums& sums, bool accept_27_sheets);

// CGAL Regular_triangulation_3 of the particles plus their periodic images within a layer grown
// until every cell is provably complete (docs/voronoi.md). Any orthogonal box, any radii.
void triangulate_with_images(const PeriodicPoints& points, CellSums& sums);

}  // namespace mm::coarse::power
