#include "sim/engine/thread_split.hpp"

#include <algorithm>
#include <atomic>
#include <omp.h>

#include "sim/engine/team_barrier.hpp"

namespace mm::sim {

void ThreadSplit::rebalance() {
  // Too little measured to tell the threads apart (a few steps of a small system): wait for more.
  constexpr double kMeasuredSeconds = 1e-3;
  constexpr std::size_t kMinimumEvaluations = 8;
  double measured = 0.0, speed_sum = 0.0;
  bool time_shared = false;
  std::vector<double> speed(busy.size());
  for (std::size_t t = 0; t < busy.size(); ++t) {
    Busy& b = busy[t];
    if (b.seconds.size() < kMinimumEvaluations || !(b.entries > 0.0)) return;
    measured += b.total_seconds;
    // A thread's speed from its median evaluation; the mean would count stalls as slow work.
    const auto quarter = b.seconds.begin() + static_cast<std::ptrdiff_t>(b.seconds.size() / 4);
    const auto middle = b.seconds.begin() + static_cast<std::ptrdiff_t>(b.seconds.size() / 2);
    std::nth_element(b.seconds.begin(), quarter, b.seconds.end());
    std::nth_element(quarter, middle, b.seconds.end());
    const double fast = *quarter, median = *middle;
    if (!(fast > 0.0)) return;
    speed[t] = b.entries / median;
    speed_sum += speed[t];
    // More than 1 in 16 evaluations at twice the lower quartile or more: the OS or the host is
    // sharing this thread's CPU with other work. A smaller share does not help it: the other
    // thread then waits for it in the stalls anyway, and spins at the barriers on a CPU it
    // shares (measured: beside a busy loop on CPU 1, 2 threads took 10.0-11.6 s with the cut set
    // by the mean, 9.6 s by the median, against 7.5-9.2 s with an equal cut).
    const auto stalled = std::count_if(b.seconds.begin(), b.seconds.end(), [&](double x) { return x >= 2.0 * fast; });
    if (16 * static_cast<std::size_t>(stalled) > b.seconds.size()) time_shared = true;
  }
  if (measured < kMeasuredSeconds) return;
  // Each thread's share in proportion to its entries per second, or back to equal shares when a
  // CPU is shared, half way from the last cut: the speeds wander with the host's load, and one
  // interval's measurement is noisy. Kept within [0.5, 1.5] x an equal share, so that a thread
  // slow for a while is not left without work.
  const double equal = 1.0 / static_cast<double>(share.size());
  double sum = 0.0;
  for (std::size_t t = 0; t < share.size(); ++t) {
    const double target = time_shared ? equal : speed[t] / speed_sum;
    share[t] = std::clamp(0.5 * (share[t] + target), 0.5 * equal, 1.5 * equal);
    sum += share[t];
  }
  for (double& s : share) s /= sum;
  for (Busy& b : busy) b.clear();
}

void ThreadSplit::update(const NeighborList& list, int threads) {
  const std::size_t n = list.rows();
  if (share.size() != static_cast<std::size_t>(threads)) {
    share.assign(threads, 1.0 / threads);
    rows_at.clear();
  }
  if (busy.size() != static_cast<std::size_t>(threads)) {
    busy.assign(threads, Busy{});
    for (Busy& b : busy) b.seconds.reserve(Busy::kSamples);  // record() then never allocates
  }
  if (holds_for(list, threads) && first.size() == n) return;
  if (balances(n)) rebalance();
  // The cuts at the shares (with equal ones, where NeighborList::row_split draws them).
  rows_at.assign(threads + 1, n);
  rows_at[0] = 0;
  double cumulative = 0.0;
  for (int t = 1; t < threads; ++t) {
    cumulative += share[t - 1];
    rows_at[t] = std::max(first_row_at_share(list.start, cumulative), rows_at[t - 1]);
  }
  // The lowest thread that adds to each particle. A thread adds to its own rows' particles and
  // to their neighbours j > i, so a particle of thread t's rows has first <= t, and only lower
  // threads can make it less. On the threads (at each rebuild of a dilute state on two threads
  // this ran on the master alone, 3.5 % of the samples, twenty-second round): each marks its own
  // rows, then lowers the particles beyond them it adds to (the border: few), by an atomic
  // minimum where two threads could meet there.
  first.resize(n);
  TeamBarrier barrier;
#pragma omp parallel num_threads(threads) if (threads > 1 && n >= kThreadedParticles)
  {
    const int team = omp_get_num_threads();
    for (int t = omp_get_thread_num(); t < threads; t += team)
      std::fill(first.begin() + rows_at[t], first.begin() + rows_at[t + 1], static_cast<std::uint16_t>(t));
    barrier.wait(team);
    for (int t = omp_get_thread_num(); t < threads; t += team) {
      const std::uint16_t mine = static_cast<std::uint16_t>(t);
      const std::size_t own_end = rows_at[t + 1];
      for (std::uint32_t k = list.start[rows_at[t]]; k < list.start[own_end]; ++k) {
        const std::uint32_t p = list.j[k];
        if (p < own_end) continue;
        std::atomic_ref<std::uint16_t> f(first[p]);
        std::uint16_t seen = f.load(std::memory_order_relaxed);
        while (mine < seen && !f.compare_exchange_weak(seen, mine, std::memory_order_relaxed)) {
        }
      }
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
