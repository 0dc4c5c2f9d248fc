#include "coarse/fields/field_grid.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace mm::coarse {

GridSpec GridSpec::for_box(const Box& box, std::array<int, 3> n) {
  for (int a = 0; a < 3; ++a)
    if (n[a] < 1 || n[a] > 4096) throw std::invalid_argument("grid size must be in 1..4096 per axis");
  // Bounded memory: the sums take 34 doubles per node and the formed fields 60 more.
  if (double(n[0]) * n[1] * n[2] > double(max_nodes))
    throw std::invalid_argument(fmt::format("grid {}x{}x{} has more than {} nodes (~{:.1f} GB of fields)", n[0],
                                            n[1], n[2], max_nodes, double(max_nodes) * 94 * 8 / 1e9));
  const Vec3 l = box.lengths();
  if (!(l.minCoeff() > 0.0) || !l.allFinite())
    throw std::invalid_argument("box lengths must be positive and finite");
  GridSpec g;
  g.n = n;
  g.lo = box.lo;
  g.length = l;
  return g;
}

double FieldSums::integral(int c) const {
  double s = 0.0;
  for (std::size_t node = 0; node < grid.nodes(); ++node) s += at(node)[c];
  return s * grid.cell_volume() / (frames > 0 ? frames : 1);
}

void FieldSums::add(const FieldSums& other) {
  if (other.grid.n != grid.n || other.data.size() != data.size())
    throw std::invalid_argument("adding field sums of different grids");
  for (std::size_t i = 0; i < data.size(); ++i) data[i] += other.data[i];
  frames += other.frames;
}

}  // namespace mm::coarse
