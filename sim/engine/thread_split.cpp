#include "sim/engine/thread_split.hpp"

#include <algorithm>
#include <limits>

namespace mm::sim {

void ThreadSplit::update(const NeighborList& list, int threads) {
  const std::size_t n = list.rows();
  if (share.size() != static_cast<std::size_t>(threads)) {
    share.assign(threads, 1.0 / threads);
    rows_at.clear();
  }
  if (holds_for(list, threads) && first.size() == n) return;
  // The cuts, as NeighborList::row_split draws them for equal shares.
  rows_at.assign(threads + 1, n);
  rows_at[0] = 0;
  double cumulative = 0.0;
  for (int t = 1; t < threads; ++t) {
    cumulative += share[t - 1];
    rows_at[t] = std::max(first_row_at_share(list.start, cumulative), rows_at[t - 1]);
  }
  constexpr std::uint16_t none = std::numeric_limits<std::uint16_t>::max();
  first.assign(n, none);
  // Threads in increasing order: the first one to claim a particle is the lowest.
  for (int t = 0; t < threads; ++t)
    for (std::size_t i = rows_at[t]; i < rows_at[t + 1]; ++i) {
      if (first[i] == none) first[i] = static_cast<std::uint16_t>(t);
      for (std::uint32_t k = list.start[i]; k < list.start[i + 1]; ++k)
        if (first[list.j[k]] == none) first[list.j[k]] = static_cast<std::uint16_t>(t);
    }
  first_runs.assign(threads, {});
  for (std::size_t i = 0; i < n;) {
    std::size_t e = i + 1;
    while (e < n && first[e] == first[i]) ++e;
    first_runs[first[i]].emplace_back(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(e));
    i = e;
  }
  revision = list.revision();
  parts = threads;
}

}  // namespace mm::sim
