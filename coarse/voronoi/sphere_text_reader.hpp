#pragma once
// A plain text list of spheres in a periodic orthogonal box (voro++-like), the `voronoi` command's
// input until the trajectory readers exist. Format (docs/voronoi.md):
//   # box xmin xmax ymin ymax zmin zmax
//   x y z r          (4 columns: id = 0-based order in the file)
//   id x y z r       (5 columns: a voro++ `-r` input file)
// Later lines starting with '#' and blank lines are skipped; every data line has the same columns.
#include <string>

#include "coarse/snapshot.hpp"

namespace mm::coarse {

// Throws std::runtime_error naming the file and line on anything it cannot read.
Snapshot read_sphere_text(const std::string& path);

}  // namespace mm::coarse
