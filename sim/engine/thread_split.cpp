#include "sim/engine/thread_split.hpp"

#include <algorithm>
#include <limits>

namespace mm::sim {

void ThreadSplit::rebalance() {
  // Too little measured to tell the threads apart (a few steps of a small system): wait for more.
  constexpr double kMeasuredSeconds = 1e-3;
  double measured = 0.0, speed_sum = 0.0;
  for (const Busy& b : busy) {
    if (!(b.seconds > 0.0 && b.entries > 0.0)) return;
    measured += b.seconds;
    speed_sum += b.entries / b.seconds;
  }
  if (measured < kMeasuredSeconds) return;
  // Each thread's share in proportion to its entries per second, half way from the last cut:
  // the speeds wander with the host's load, and one interval's measurement is noisy. Kept within
  // [0.5, 1.5] x an equal share, so that a thread stalled once is not left without work.
  const double equal = 1.0 / static_cast<double>(share.size());
  double sum = 0.0;
  for (std::size_t t = 0; t < share.size(); ++t) {
    const double target = busy[t].entries / busy[t].seconds / speed_sum;
    share[t] = std::clamp(0.5 * (share[t] + target), 0.5 * equal, 1.5 * equal);
    sum += share[t];
  }
  for (double& s : share) s /= sum;
  for (Busy& b : busy) b = Busy{};
}

void ThreadSplit::update(const NeighborList& list, int threads) {
  const std::size_t n = list.rows();
  if (share.size() != static_cast<std::size_t>(threads)) {
    share.assign(threads, 1.0 / threads);
    rows_at.clear();
  }
  if (busy.size() != static_cast<std::size_t>(threads)) busy.assign(threads, Busy{});
  if (holds_for(list, threads) && first.size() == n) return;
  if (balance) rebalance();
  // The cuts at the shares (with equal ones, where NeighborList::row_split draws them).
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
