#include "sim/engine/neighbor_list.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <omp.h>
#include <utility>

#include "sim/engine/cell_scan.hpp"
#include "sim/engine/huge_pages.hpp"
#include "sim/engine/team_barrier.hpp"

namespace mm::sim {

namespace {

std::atomic<std::uint64_t> last_revision{0};  // shared by all lists: a revision names one list's state

// The positions as fractions of the box: what the displacement checks measure against.
void keep_reference_positions(const Particles& p, const PeriodicCube& box, std::vector<double>& x_ref,
                              std::vector<double>& y_ref, std::vector<double>& z_ref, int threads,
                              const std::vector<std::uint32_t>& rows) {
  const std::size_t n = p.size();
  const double inv_L = 1.0 / box.length;
  x_ref.resize(n);
  y_ref.resize(n);
  z_ref.resize(n);
  on_own_particles(n, threads, rows, [&](std::size_t begin, std::size_t end, int) {
    for (std::size_t i = begin; i < end; ++i) {
      x_ref[i] = p.x[i] * inv_L;
      y_ref[i] = p.y[i] * inv_L;
      z_ref[i] = p.z[i] * inv_L;
    }
  });
}

// The rows of n particles, each thread building its share of consecutive rows: fill(begin, end,
// out) puts rows [begin, end) into out and each row's length into row_start[a + 1]; the threads'
// rows are then joined in order into row_j, and row_start made offsets.
template <class Fill>
void rows_by_threads(std::size_t n, bool one_thread, std::vector<std::vector<std::uint32_t>>& thread_rows,
                     std::vector<std::uint32_t>& row_start, std::vector<std::uint32_t>& row_j, Fill fill,
                     const std::vector<std::uint32_t>* weights = nullptr) {
  const int threads = one_thread ? 1 : threads_for_particles(n);
  thread_rows.resize(threads);
  TeamBarrier barrier;  // libgomp's costs a system call (team_barrier.hpp); a dilute state rebuilds often
#pragma omp parallel num_threads(threads)
  {
    // the team OpenMP gave (it may be smaller than asked for), not the number asked for
    const std::size_t t = omp_get_thread_num(), team = omp_get_num_threads();
    const auto [begin, end] = weights ? this_threads_entries(*weights) : this_threads_share(n);
    std::vector<std::uint32_t>& mine = thread_rows[t];
    fill(begin, end, mine);
    barrier.wait(static_cast<int>(team));
    if (t == 0) {
      std::size_t total = 0;
      for (std::size_t u = 0; u < team; ++u) total += thread_rows[u].size();
      row_j.resize(total);
    }
    barrier.wait(static_cast<int>(team));
    std::size_t offset = 0;  // entries of the threads before this one
    for (std::size_t u = 0; u < t; ++u) offset += thread_rows[u].size();
    std::copy(mine.begin(), mine.end(), row_j.begin() + static_cast<std::ptrdiff_t>(offset));
    for (std::size_t a = begin; a < end; ++a) row_start[a + 1] = static_cast<std::uint32_t>(offset += row_start[a + 1]);
  }
}

}  // namespace

int threads_for_particles(std::size_t particles) {
  return particles >= kThreadedParticles ? std::max(1, omp_get_max_threads()) : 1;
}

std::pair<std::size_t, std::size_t> this_threads_share(std::size_t n) {
  const std::size_t t = omp_get_thread_num(), team = omp_get_num_threads();
  return {n * t / team, n * (t + 1) / team};
}

std::pair<std::size_t, std::size_t> this_threads_entries(const std::vector<std::uint32_t>& start) {
  if (start.empty()) return {0, 0};
  const std::size_t t = omp_get_thread_num(), team = omp_get_num_threads(), n = start.size() - 1;
  auto cut = [&](std::size_t part) {
    if (part == 0) return std::size_t{0};
    if (part >= team) return n;
    return first_row_at_share(start, static_cast<double>(part) / static_cast<double>(team));
  };
  return {cut(t), cut(t + 1)};
}

void NeighborList::mark_changed() { revision_ = ++last_revision; }

NeighborList::DisplacementCheck NeighborList::check_since(const std::vector<double>& x_ref,
                                                          const std::vector<double>& y_ref,
                                                          const std::vector<double>& z_ref, double built,
                                                          double built_skin, double kept_skin,
                                                          const PeriodicCube& box) const {
  const double L = box.length;
  const double s = L / built;
  const double reach = 2.0 * max_radius_;
  // A pair left out had distance >= a_i + a_j + built_skin; after the affine scaling s and
  // non-affine displacements up to d each it is >= (a_i + a_j + built_skin) s - 2 d, which must
  // stay >= a_i + a_j + kept_skin (worst: the largest pair).
  const double allowed = 0.5 * ((reach + built_skin) * std::min(s, 1.0) - (reach + kept_skin));
  return {x_ref.data(), y_ref.data(), z_ref.data(), L, 0.5 * L, allowed * allowed, !(allowed > 0.0)};
}

NeighborList::DisplacementCheck NeighborList::displacement_check(std::size_t particles,
                                                                 const PeriodicCube& box) const {
  // every missing pair out of contact
  DisplacementCheck check = check_since(x_ref_, y_ref_, z_ref_, length_at_build_, skin_, 0.0, box);
  check.rebuild_anyway = check.rebuild_anyway || start.size() != particles + 1;
  return check;
}

std::size_t first_row_at_share(const std::vector<std::uint32_t>& start, double fraction) {
  const auto target = static_cast<std::uint32_t>(static_cast<double>(start.back()) * fraction);
  return static_cast<std::size_t>(std::lower_bound(start.begin(), start.end() - 1, target) - start.begin());
}

std::size_t NeighborList::row_split(std::size_t part, std::size_t parts) const {
  if (part == 0) return 0;
  if (part >= parts) return rows();
  return first_row_at_share(start, static_cast<double>(part) / static_cast<double>(parts));
}

void NeighborList::build(const Particles& p, const PeriodicCube& box) {
  old_start_.swap(start);
  old_j_.swap(j);
  old_delta_max_.swap(delta_max);
  old_xi_x_.swap(xi_x);
  old_xi_y_.swap(xi_y);
  old_xi_z_.swap(xi_z);
  old_sliding_.swap(sliding);
  const int threads = one_thread_ ? 1 : threads_for_particles(p.size());
  if (candidate_skin_ > skin_) {
    if (!candidates_hold(p, box, threads)) {
      collect_candidates(p, box, candidate_skin_, candidate_start_, candidate_j_);
      keep_reference_positions(p, box, candidate_x_ref_, candidate_y_ref_, candidate_z_ref_, threads, old_start_);
      candidates_length_ = box.length;
      candidates_valid_ = true;
      ++cell_builds_;
    }
    filter_candidates(p, box);
  } else {
    collect_candidates(p, box, skin_, start, j);
    ++cell_builds_;
  }
  transfer_history();
  keep_reference_positions(p, box, x_ref_, y_ref_, z_ref_, threads, start);
  length_at_build_ = box.length;
  ++builds_;
  mark_changed();
  for (auto* v : {&start, &j}) keep_on_huge_pages(*v);
  for (auto* v : {&delta_max, &xi_x, &xi_y, &xi_z}) keep_on_huge_pages(*v);
  keep_on_huge_pages(sliding);
}

bool NeighborList::candidates_hold(const Particles& p, const PeriodicCube& box, int threads) const {
  const std::size_t n = p.size();
  if (!candidates_valid_ || candidate_start_.size() != n + 1 || candidate_x_ref_.size() != n) return false;
  // the filter must see every pair it keeps among the candidates
  const DisplacementCheck check = check_since(candidate_x_ref_, candidate_y_ref_, candidate_z_ref_,
                                              candidates_length_, candidate_skin_, skin_, box);
  if (check.rebuild_anyway) return false;
  std::vector<std::uint8_t> far(static_cast<std::size_t>(threads), 0);  // per thread: one of its own moved too far
  // by the list just used (build() swapped it into old_start_), as the drift cut the particles
  on_own_particles(n, threads, old_start_, [&](std::size_t begin, std::size_t end, int t) {
    for (std::size_t i = begin; i < end; ++i)
      if (check.too_far(i, p.x[i], p.y[i], p.z[i])) {  // also NaN
        far[static_cast<std::size_t>(t)] = 1;
        break;
      }
  });
  for (const std::uint8_t f : far)
    if (f) return false;
  return true;
}

void NeighborList::filter_candidates(const Particles& p, const PeriodicCube& box) {
  const std::size_t n = p.size();
  const double L = box.length, half = 0.5 * L;
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict z = p.z.data();
  const double* __restrict radius = p.radius.data();
  const std::uint32_t* __restrict from_start = candidate_start_.data();
  const std::uint32_t* __restrict from_j = candidate_j_.data();
  start.assign(n + 1, 0);
  // Rows [begin, end) into out; start[a + 1] gets row a's length (rows_by_threads).
  auto fill = [&](std::size_t begin, std::size_t end, std::vector<std::uint32_t>& out) {
    out.resize(from_start[end] - from_start[begin]);
    std::uint32_t* __restrict kept = out.data();
    std::uint32_t m = 0;
    for (std::size_t a = begin; a < end; ++a) {
      // scan_members_scalar's test: reach (a_a + skin) + a_b, minimum image of x_a - x_b
      const double xa = x[a], ya = y[a], za = z[a], reach = radius[a] + skin_;
      const std::uint32_t row_begin = m;
      for (std::uint32_t k = from_start[a]; k < from_start[a + 1]; ++k) {
        const std::uint32_t b = from_j[k];
        const double ddx = minimum_image(xa - x[b], L, half);
        const double ddy = minimum_image(ya - y[b], L, half);
        const double ddz = minimum_image(za - z[b], L, half);
        const double cut = reach + radius[b];
        kept[m] = b;
        m += static_cast<std::uint32_t>(ddx * ddx + ddy * ddy + ddz * ddz < cut * cut);
      }
      start[a + 1] = m - row_begin;
    }
    out.resize(m);
  };
  rows_by_threads(n, one_thread_, thread_rows_, start, j, fill, &candidate_start_);
}

void NeighborList::collect_candidates(const Particles& p, const PeriodicCube& box, double skin,
                                      std::vector<std::uint32_t>& row_start, std::vector<std::uint32_t>& row_j) {
  const std::size_t n = p.size();
  const double L = box.length, half = 0.5 * L;
  max_radius_ = n ? *std::max_element(p.radius.begin(), p.radius.end()) : 0.0;
  const double reach = 2.0 * max_radius_ + skin;
  row_start.assign(n + 1, 0);
  row_j.clear();
  const int nc = static_cast<int>(std::floor(L / reach));
  if (nc < 3) {  // box too small for distinct neighbour cells: all pairs (minimum image)
    for (std::size_t a = 0; a < n; ++a) {
      for (std::size_t b = a + 1; b < n; ++b) {
        const double dx = minimum_image(p.x[a] - p.x[b], L, half);
        const double dy = minimum_image(p.y[a] - p.y[b], L, half);
        const double dz = minimum_image(p.z[a] - p.z[b], L, half);
        const double cut = p.radius[a] + p.radius[b] + skin;
        if (dx * dx + dy * dy + dz * dz < cut * cut) row_j.push_back(static_cast<std::uint32_t>(b));
      }
      row_start[a + 1] = static_cast<std::uint32_t>(row_j.size());
    }
    return;
  }
  bin_into_cells(p, nc, L);
  auto fill = [&](std::size_t begin, std::size_t end, std::vector<std::uint32_t>& out) {
    out.clear();
    collect_rows(p, box, nc, skin, begin, end, out, row_start.data());
  };
  rows_by_threads(n, one_thread_, thread_rows_, row_start, row_j, fill);
}

void NeighborList::bin_into_cells(const Particles& p, int nc, double L) {
  const std::size_t n = p.size();
  const double inv_cell = nc / L;
  auto cell_of = [&](double c) {
    const int k = static_cast<int>(c * inv_cell);
    return k >= nc ? nc - 1 : (k < 0 ? 0 : k);
  };
  const std::size_t ncells = static_cast<std::size_t>(nc) * nc * nc;
  cell_start_.assign(ncells + 1, 0);
  cell_xyz_.resize(3 * n);
  cell_of_.resize(n);
  for (std::size_t a = 0; a < n; ++a) {
    const int cx = cell_of(p.x[a]), cy = cell_of(p.y[a]), cz = cell_of(p.z[a]);
    cell_xyz_[3 * a] = cx;
    cell_xyz_[3 * a + 1] = cy;
    cell_xyz_[3 * a + 2] = cz;
    const std::uint32_t c = static_cast<std::uint32_t>((static_cast<std::size_t>(cz) * nc + cy) * nc + cx);
    cell_of_[a] = c;
    ++cell_start_[c + 1];
  }
  for (std::size_t c = 0; c < ncells; ++c) cell_start_[c + 1] += cell_start_[c];
  // Members of each cell, in increasing index, with their coordinates beside them: the distance
  // test reads them in sequence.
  binned_index_.resize(n);
  binned_x_.resize(n);
  binned_y_.resize(n);
  binned_z_.resize(n);
  binned_radius_.resize(n);
  cell_fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t a = 0; a < n; ++a) {
    const std::uint32_t q = cell_fill_[cell_of_[a]]++;
    binned_index_[q] = static_cast<std::uint32_t>(a);
    binned_x_[q] = p.x[a];
    binned_y_[q] = p.y[a];
    binned_z_[q] = p.z[a];
    binned_radius_[q] = p.radius[a];
  }
}

namespace {

// What the row collection reads: the particles, and the cells' members in sequence.
struct CellView {
  const double *x, *y, *z, *radius;
  const int* cell_xyz;
  const std::uint32_t* cell_start;
  BinnedMembers members;
  double skin;
  int nc;
};

// Rows [begin, end) into `out`, row after row, each sorted; counts[a + 1] gets row a's length.
template <bool Avx512>
void collect_rows_of(const CellView& v, std::size_t begin, std::size_t end, std::vector<std::uint32_t>& out,
                     std::uint32_t* counts) {
  const int nc = v.nc;
  const std::uint32_t* __restrict cell_start = v.cell_start;
  std::vector<std::uint32_t> row(64);
  MemberRange ranges[18];
  for (std::size_t a = begin; a < end; ++a) {
    const ScanQuery q{static_cast<std::uint32_t>(a), v.x[a], v.y[a], v.z[a], v.radius[a] + v.skin};
    const int cx = v.cell_xyz[3 * a], cy = v.cell_xyz[3 * a + 1], cz = v.cell_xyz[3 * a + 2];
    // The three cells along x of each (y, z) neighbour row are adjacent in the binned arrays:
    // one range (two where the row wraps round the box), 9 to 18 ranges instead of 27 cells,
    // which matters in dilute states, where most cells are empty.
    int count = 0;
    std::size_t members = 0;
    auto add = [&](std::uint32_t from, std::uint32_t to) {
      ranges[count++] = {from, to};
      members += to - from;
    };
    for (int dz = -1; dz <= 1; ++dz) {
      const int iz = (cz + dz + nc) % nc;
      for (int dy = -1; dy <= 1; ++dy) {
        const int iy = (cy + dy + nc) % nc;
        const std::size_t base = (static_cast<std::size_t>(iz) * nc + iy) * nc;
        if (cx > 0 && cx < nc - 1) {
          add(cell_start[base + cx - 1], cell_start[base + cx + 2]);
        } else if (cx == 0) {
          add(cell_start[base], cell_start[base + 2]);
          add(cell_start[base + nc - 1], cell_start[base + nc]);
        } else {
          add(cell_start[base + nc - 2], cell_start[base + nc]);
          add(cell_start[base], cell_start[base + 1]);
        }
      }
    }
    if (row.size() < members + 7) row.resize(2 * members + 7);
    const std::size_t m = Avx512 ? scan_ranges_avx512(q, v.members, ranges, count, row.data(), 0)
                                 : scan_ranges_scalar(q, v.members, ranges, count, row.data(), 0);
    std::sort(row.begin(), row.begin() + static_cast<std::ptrdiff_t>(m));
    out.insert(out.end(), row.begin(), row.begin() + static_cast<std::ptrdiff_t>(m));
    counts[a + 1] = static_cast<std::uint32_t>(m);
  }
}

}  // namespace

void NeighborList::collect_rows(const Particles& p, const PeriodicCube& box, int nc, double skin, std::size_t begin,
                                std::size_t end, std::vector<std::uint32_t>& out, std::uint32_t* counts) {
  const BinnedMembers members{binned_x_.data(), binned_y_.data(), binned_z_.data(), binned_radius_.data(),
                              binned_index_.data(), box.length, 0.5 * box.length};
  const CellView view{p.x.data(), p.y.data(), p.z.data(), p.radius.data(), cell_xyz_.data(), cell_start_.data(),
                      members, skin, nc};
  if (cpu_has_avx512_scan()) collect_rows_of<true>(view, begin, end, out, counts);
  else collect_rows_of<false>(view, begin, end, out, counts);
}


void NeighborList::transfer_history() {
  if (start.empty()) return;
  const std::size_t m = j.size(), n = start.size() - 1;
  // Sized here, filled below row by row (zero, or the old history): on threads, each its rows.
  // At the rebuilds of a dilute state on two threads this ran on the master alone (2.2 % of the
  // samples, docs/performance.md, twenty-second round).
  delta_max.resize(m);
  if (with_spring_) {
    xi_x.resize(m);
    xi_y.resize(m);
    xi_z.resize(m);
    sliding.resize(m);
  }
  const bool transfer = old_start_.size() == start.size();  // not at the first build, nor after N changed
  const int threads = one_thread_ ? 1 : threads_for_particles(n);
  on_own_particles(n, threads, start, [&](std::size_t begin, std::size_t end, int) {
    const std::uint32_t e0 = start[begin], e1 = start[end];
    std::fill(delta_max.begin() + e0, delta_max.begin() + e1, 0.0);
    if (with_spring_) {
      for (auto* v : {&xi_x, &xi_y, &xi_z}) std::fill(v->begin() + e0, v->begin() + e1, 0.0);
      std::fill(sliding.begin() + e0, sliding.begin() + e1, std::uint8_t{0});
    }
    for (std::size_t a = begin; transfer && a < end; ++a) {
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
  });
}

void NeighborList::renumber(const std::vector<std::uint32_t>& order) {
  const std::size_t n = order.size();
  candidates_valid_ = false;  // in the old numbering
  if (start.size() != n + 1) return;  // no list yet: nothing to hand on
  mark_changed();
  std::vector<std::uint32_t> new_of_old(n);
  for (std::size_t i = 0; i < n; ++i) new_of_old[order[i]] = static_cast<std::uint32_t>(i);
  // The entries with history (a contact of the last force evaluation) go, in the new numbering,
  // into the previous list's arrays: build() overwrites those next anyway, and they have the
  // room, so the renumbering allocates nothing of the list's size. (It used to build new arrays
  // and sort an array of all entries: at 1e6 particles that, and the reallocations it caused at
  // the next builds, raised the peak RSS by ~140 MB, docs/performance.md, twenty-second round.)
  // A counting sort by the new row, then each row (a few entries) by column.
  const auto has_history = [&](std::uint32_t k) {
    return delta_max[k] != 0.0 || (with_spring_ && (xi_x[k] != 0.0 || xi_y[k] != 0.0 || xi_z[k] != 0.0 || sliding[k]));
  };
  old_start_.assign(n + 1, 0);
  for (std::size_t a = 0; a < n; ++a)
    for (std::uint32_t k = start[a]; k < start[a + 1]; ++k)
      if (has_history(k)) ++old_start_[std::min(new_of_old[a], new_of_old[j[k]]) + 1];
  for (std::size_t a = 0; a < n; ++a) old_start_[a + 1] += old_start_[a];
  const std::size_t m = old_start_[n];
  // per new entry: the old entry, and whether the pair's order flipped (the spring of a row is
  // the elongation of the row's particle against the column's: it changes sign)
  std::vector<std::uint32_t> from(m), fill(old_start_.begin(), old_start_.end() - 1);
  std::vector<std::uint8_t> flipped(m);
  old_j_.resize(m);
  for (std::size_t a = 0; a < n; ++a)
    for (std::uint32_t k = start[a]; k < start[a + 1]; ++k) {
      if (!has_history(k)) continue;
      const std::uint32_t u = new_of_old[a], v = new_of_old[j[k]];
      const std::uint32_t e = fill[std::min(u, v)]++;
      old_j_[e] = std::max(u, v);
      from[e] = k;
      flipped[e] = u > v;
    }
  for (std::size_t r = 0; r < n; ++r)  // insertion sort of each row by column
    for (std::uint32_t e = old_start_[r] + 1; e < old_start_[r + 1]; ++e)
      for (std::uint32_t f = e; f > old_start_[r] && old_j_[f - 1] > old_j_[f]; --f) {
        std::swap(old_j_[f - 1], old_j_[f]);
        std::swap(from[f - 1], from[f]);
        std::swap(flipped[f - 1], flipped[f]);
      }
  old_delta_max_.resize(m);
  for (std::size_t e = 0; e < m; ++e) old_delta_max_[e] = delta_max[from[e]];
  const std::size_t springs = with_spring_ ? m : 0;
  for (auto [to, of] : {std::pair{&old_xi_x_, &xi_x}, {&old_xi_y_, &xi_y}, {&old_xi_z_, &xi_z}}) {
    to->resize(springs);
    for (std::size_t e = 0; e < springs; ++e) (*to)[e] = (flipped[e] ? -1.0 : 1.0) * (*of)[from[e]];
  }
  old_sliding_.resize(springs);
  for (std::size_t e = 0; e < springs; ++e) old_sliding_[e] = sliding[from[e]];
  start.swap(old_start_);
  j.swap(old_j_);
  delta_max.swap(old_delta_max_);
  xi_x.swap(old_xi_x_);
  xi_y.swap(old_xi_y_);
  xi_z.swap(old_xi_z_);
  sliding.swap(old_sliding_);
}

}  // namespace mm::sim
