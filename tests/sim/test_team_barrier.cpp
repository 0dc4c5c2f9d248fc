// TeamBarrier: no thread leaves before all have arrived, and each then sees what the others
// wrote before it; also with more threads than CPUs (its yield), and round after round.
#include <gtest/gtest.h>

#include <omp.h>
#include <vector>

#include "sim/engine/team_barrier.hpp"

using mm::sim::TeamBarrier;

namespace {
// Each of `threads` threads writes its slot in round r, meets the others, and checks every slot
// holds round r; then meets them again before the next round overwrites the slots. Returns the
// rounds in which some thread saw a stale slot, and the team OpenMP gave.
std::pair<int, int> stale_rounds(int threads, int rounds) {
  TeamBarrier barrier;
  std::vector<int> slot(static_cast<std::size_t>(threads) * 16, -1);  // a line apart
  int stale = 0, team = 0;
#pragma omp parallel num_threads(threads) reduction(+ : stale)
  {
    const int t = omp_get_thread_num(), size = omp_get_num_threads();
#pragma omp single
    team = size;
    for (int r = 0; r < rounds; ++r) {
      slot[static_cast<std::size_t>(t) * 16] = r;  // plain writes: the barrier orders them
      barrier.wait(size);
      for (int u = 0; u < size; ++u)
        if (slot[static_cast<std::size_t>(u) * 16] != r) ++stale;
      barrier.wait(size);
    }
  }
  return {stale, team};
}
}  // namespace

TEST(TeamBarrier, EveryThreadSeesEveryWriteBeforeTheBarrier) {
  const auto [stale, team] = stale_rounds(2, 20000);
  EXPECT_EQ(stale, 0);
  EXPECT_EQ(team, 2);
}

TEST(TeamBarrier, MoreThreadsThanCpusStillMeet) {
  // 8 threads on this 2-CPU machine: the waiting ones must yield for the rest to arrive
  const auto [stale, team] = stale_rounds(8, 300);
  EXPECT_EQ(stale, 0);
  EXPECT_EQ(team, 8);
}
