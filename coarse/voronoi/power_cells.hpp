#pragma once
// Power (Laguerre, radical) cells of a polydisperse sphere packing in a periodic orthogonal box:
// the cell of particle i is the set of points y with |y - x_i|^2 - r_i^2 <= |y - x_j|^2 - r_j^2
// for every j (all periodic images). Per-particle cell volume, local volume fraction and its
// overlap-corrected version (docs/voronoi.md). This header does not include CGAL.

#include <cstddef>
#include <string>
#include <vector>

#include "coarse/snapshot.hpp"

namespace mm::coarse {

struct PowerCells {
  // One entry per particle, in the snapshot's order.
  std::vector<double> cell_volume;                        // 0 for a hidden particle
  std::vector<double> local_volume_fraction;              // (4/3 pi r^3) / cell volume; NaN if hidden
  std::vector<double> overlap_corrected_volume_fraction;  // vol(ball inside own cell) / cell volume
  std::vector<int> neighbour_count;                       // faces of the cell (0 if hidden)
  std::size_t hidden = 0;  // particles whose power cell is empty
  // Added beyond the agreed API: how the result was obtained and how exact it is.
  std::vector<double> ball_volume_in_cell;  // 4/3 pi r^3 minus the caps beyond the radical planes
  std::size_t overlap_correction_inexact = 0;  // particles with two intersecting caps (triple overlap)
  std::string method;  // "periodic 1-sheeted", "periodic 27-sheeted" or "images"
};

enum class PowerCellMethod {
  automatic,  // CGAL periodic triangulation if its conditions hold and it ends 1-sheeted, else images
  periodic,   // CGAL Periodic_3_regular_triangulation_3 only (cube, r < L/8); refuses otherwise
  images,     // CGAL Regular_triangulation_3 of the particles and enough periodic images
};

// Throws std::runtime_error (naming snapshot.source) for a triclinic or non-periodic box, missing
// or invalid radii, non-finite positions, or when `periodic` is asked for and CGAL's conditions fail.
PowerCells compute_power_cells(const Snapshot& snapshot,
                               PowerCellMethod method = PowerCellMethod::automatic);

}  // namespace mm::coarse
