#pragma once
// `micromacro voronoi`: read one snapshot, compute its power cells, write the per-particle CSV.
#include <cstddef>
#include <string>

#include "coarse/voronoi/power_cells.hpp"

namespace mm::coarse {

struct VoronoiFileSummary {
  std::size_t particles = 0, hidden = 0, overlap_correction_inexact = 0;
  std::string method;
  double volume_fraction = 0.0;                    // sum of ball volumes / box volume
  double overlap_corrected_volume_fraction = 0.0;  // volume of the union of balls / box volume
  double cell_volume_sum_error = 0.0;              // sum of cell volumes / box volume - 1
};

// Columns: id,radius,cell_volume,local_volume_fraction,local_volume_fraction_overlap_corrected,neighbours (docs/voronoi.md).
// Writes `out` through a temporary file, so a failed run leaves no partial CSV.
VoronoiFileSummary write_power_cells_csv(const Snapshot& snapshot, const PowerCells& cells,
                                         const std::string& out);

// The whole command: `input` is a sphere text file (sphere_text_reader.hpp; frame must be 0), our
// H5MD trajectory, or a dump the dump readers know (LAMMPS, LIGGGHTS, MercuryDPM); `frame` from 0.
VoronoiFileSummary voronoi_file(const std::string& input, long frame, const std::string& out,
                                PowerCellMethod method);

}  // namespace mm::coarse
