#pragma once
// Which order the spatial sort renumbers the particles in (spatial_sort.hpp); a scene's
// `[integration] sort_order` ("rows", the default, or "morton").
//
// Morton is the other order, for many threads. The threads take contiguous index ranges, which
// are slabs in z by rows of cells and compact blocks along the curve. From 8 threads the slabs
// have more border (particles that a lower range reads): 0.26 against 0.17 of the particles at
// N = 5000 and 8 threads, 0.17 against 0.085 at 1.25e5 and 16, the same at 2 and 4
// (tests/benchmarks/sort_order_border.py). Not measured in time: the machines here have 2 cores.

namespace mm::sim {

enum class SortOrder { cell_rows, morton };

}  // namespace mm::sim
