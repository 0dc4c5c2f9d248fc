#include "sim/engine/thread_split.hpp"

#include <limits>

namespace mm::sim {

void ThreadSplit::update(const NeighborList& list, int threads) {
  const std::size_t n = list.rows();
  if (revision == list.revision() && parts == threads && first.size() == n) return;
  constexpr std::uint16_t none = std::numeric_limits<std::uint16_t>::max();
  first.assign(n, none);
  // Threads in increasing order: the first one to claim a particle is the lowest.
  for (int t = 0; t < threads; ++t) {
    const std::size_t begin = list.row_split(t, threads), end = list.row_split(t + 1, threads);
    for (std::size_t i = begin; i < end; ++i) {
      if (first[i] == none) first[i] = static_cast<std::uint16_t>(t);
      for (std::uint32_t k = list.start[i]; k < list.start[i + 1]; ++k)
        if (first[list.j[k]] == none) first[list.j[k]] = static_cast<std::uint16_t>(t);
    }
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
