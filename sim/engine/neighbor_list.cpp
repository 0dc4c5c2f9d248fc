#include "sim/engine/neighbor_list.hpp"

#include <algorithm>
#include <cmath>

#include "sim/engine/huge_pages.hpp"

namespace mm::sim {

NeighborList::DisplacementCheck NeighborList::displacement_check(std::size_t particles,
                                                                 const PeriodicCube& box) const {
  const double L = box.length;
  const double s = L / length_at_build_;
  const double reach = 2.0 * max_radius_;
  // Largest non-affine displacement that keeps every missing pair out of contact.
  const double allowed = 0.5 * ((reach + skin_) * std::min(s, 1.0) - reach);
  const bool anyway = start.size() != particles + 1 || !(allowed > 0.0);
  return {x_ref_.data(), y_ref_.data(), z_ref_.data(), L, 0.5 * L, allowed * allowed, anyway};
}

void NeighborList::build(const Particles& p, const PeriodicCube& box) {
  old_start_.swap(start);
  old_j_.swap(j);
  old_delta_max_.swap(delta_max);
  old_xi_x_.swap(xi_x);
  old_xi_y_.swap(xi_y);
  old_xi_z_.swap(xi_z);
  old_sliding_.swap(sliding);
  collect_candidates(p, box);
  transfer_history();
  const std::size_t n = p.size();
  const double inv_L = 1.0 / box.length;
  x_ref_.resize(n);
  y_ref_.resize(n);
  z_ref_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    x_ref_[i] = p.x[i] * inv_L;
    y_ref_[i] = p.y[i] * inv_L;
    z_ref_[i] = p.z[i] * inv_L;
  }
  length_at_build_ = box.length;
  ++builds_;
  for (auto* v : {&start, &j}) keep_on_huge_pages(*v);
  for (auto* v : {&delta_max, &xi_x, &xi_y, &xi_z}) keep_on_huge_pages(*v);
  keep_on_huge_pages(sliding);
}

void NeighborList::collect_candidates(const Particles& p, const PeriodicCube& box) {
  const std::size_t n = p.size();
  const double L = box.length, half = 0.5 * L;
  max_radius_ = n ? *std::max_element(p.radius.begin(), p.radius.end()) : 0.0;
  const double reach = 2.0 * max_radius_ + skin_;
  start.assign(n + 1, 0);
  j.clear();
  auto is_neighbor = [&](std::size_t a, std::size_t b) {
    const double dx = minimum_image(p.x[a] - p.x[b], L, half);
    const double dy = minimum_image(p.y[a] - p.y[b], L, half);
    const double dz = minimum_image(p.z[a] - p.z[b], L, half);
    const double cut = p.radius[a] + p.radius[b] + skin_;
    return dx * dx + dy * dy + dz * dz < cut * cut;
  };
  const int nc = static_cast<int>(std::floor(L / reach));
  if (nc < 3) {  // box too small for distinct neighbour cells: all pairs (minimum image)
    for (std::size_t a = 0; a < n; ++a) {
      for (std::size_t b = a + 1; b < n; ++b)
        if (is_neighbor(a, b)) j.push_back(static_cast<std::uint32_t>(b));
      start[a + 1] = static_cast<std::uint32_t>(j.size());
    }
    return;
  }
  const double inv_cell = nc / L;
  auto cell_of = [&](double c) {
    int k = static_cast<int>(c * inv_cell);
    return k >= nc ? nc - 1 : (k < 0 ? 0 : k);
  };
  const std::size_t ncells = static_cast<std::size_t>(nc) * nc * nc;
  cell_head_.assign(ncells, UINT32_MAX);
  cell_next_.assign(n, UINT32_MAX);
  std::vector<int> cx(n), cy(n), cz(n);
  for (std::size_t a = 0; a < n; ++a) {
    cx[a] = cell_of(p.x[a]);
    cy[a] = cell_of(p.y[a]);
    cz[a] = cell_of(p.z[a]);
    const std::size_t c = (static_cast<std::size_t>(cz[a]) * nc + cy[a]) * nc + cx[a];
    cell_next_[a] = cell_head_[c];
    cell_head_[c] = static_cast<std::uint32_t>(a);
  }
  std::vector<std::uint32_t> row;
  for (std::size_t a = 0; a < n; ++a) {
    row.clear();
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int ix = (cx[a] + dx + nc) % nc, iy = (cy[a] + dy + nc) % nc,
                    iz = (cz[a] + dz + nc) % nc;
          for (std::uint32_t b = cell_head_[(static_cast<std::size_t>(iz) * nc + iy) * nc + ix];
               b != UINT32_MAX; b = cell_next_[b])
            if (b > a && is_neighbor(a, b)) row.push_back(b);
        }
    std::sort(row.begin(), row.end());
    j.insert(j.end(), row.begin(), row.end());
    start[a + 1] = static_cast<std::uint32_t>(j.size());
  }
}

void NeighborList::transfer_history() {
  const std::size_t m = j.size();
  delta_max.assign(m, 0.0);
  if (with_spring_) {
    xi_x.assign(m, 0.0);
    xi_y.assign(m, 0.0);
    xi_z.assign(m, 0.0);
    sliding.assign(m, 0);
  }
  if (old_start_.size() != start.size()) return;  // first build, or particle count changed
  const std::size_t n = start.size() - 1;
  for (std::size_t a = 0; a < n; ++a) {
    std::uint32_t k = start[a], ko = old_start_[a];
    const std::uint32_t k_end = start[a + 1], ko_end = old_start_[a + 1];
    while (k < k_end && ko < ko_end) {
      if (j[k] < old_j_[ko]) { ++k; continue; }
      if (old_j_[ko] < j[k]) { ++ko; continue; }
      delta_max[k] = old_delta_max_[ko];
      if (with_spring_) {
        xi_x[k] = old_xi_x_[ko];
        xi_y[k] = old_xi_y_[ko];
        xi_z[k] = old_xi_z_[ko];
        sliding[k] = old_sliding_[ko];
      }
      ++k;
      ++ko;
    }
  }
}

void NeighborList::renumber(const std::vector<std::uint32_t>& order) {
  const std::size_t n = order.size();
  if (start.size() != n + 1) return;  // no list yet: nothing to hand on
  std::vector<std::uint32_t> new_of_old(n);
  for (std::size_t i = 0; i < n; ++i) new_of_old[order[i]] = static_cast<std::uint32_t>(i);
  // Entries with history (a contact of the last force evaluation), as (row, column, old entry).
  // The spring of a row is the elongation of the row's particle against the column's: when the
  // renumbering swaps the two, the spring changes sign.
  struct Entry { std::uint32_t row, col, k; bool flipped; };
  std::vector<Entry> kept;
  for (std::size_t a = 0; a < n; ++a)
    for (std::uint32_t k = start[a]; k < start[a + 1]; ++k) {
      const bool history = delta_max[k] != 0.0 ||
                           (with_spring_ && (xi_x[k] != 0.0 || xi_y[k] != 0.0 || xi_z[k] != 0.0 || sliding[k]));
      if (!history) continue;
      const std::uint32_t u = new_of_old[a], v = new_of_old[j[k]];
      kept.push_back({std::min(u, v), std::max(u, v), k, u > v});
    }
  std::sort(kept.begin(), kept.end(),
            [](const Entry& e, const Entry& f) { return e.row != f.row ? e.row < f.row : e.col < f.col; });
  const std::size_t m = kept.size();
  std::vector<std::uint32_t> new_start(n + 1, 0), new_j(m);
  std::vector<double> dm(m), xx(with_spring_ ? m : 0), xy(xx.size()), xz(xx.size());
  std::vector<std::uint8_t> sl(xx.size());
  for (std::size_t e = 0; e < m; ++e) {
    const Entry& en = kept[e];
    ++new_start[en.row + 1];
    new_j[e] = en.col;
    dm[e] = delta_max[en.k];
    if (with_spring_) {
      const double sign = en.flipped ? -1.0 : 1.0;
      xx[e] = sign * xi_x[en.k];
      xy[e] = sign * xi_y[en.k];
      xz[e] = sign * xi_z[en.k];
      sl[e] = sliding[en.k];
    }
  }
  for (std::size_t a = 0; a < n; ++a) new_start[a + 1] += new_start[a];
  start.swap(new_start);
  j.swap(new_j);
  delta_max.swap(dm);
  xi_x.swap(xx);
  xi_y.swap(xy);
  xi_z.swap(xz);
  sliding.swap(sl);
}

}  // namespace mm::sim
