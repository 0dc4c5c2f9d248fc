#pragma once
// A barrier for the threads of one OpenMP parallel region, spinning on one shared cache line.
// libgomp's barrier (`#pragma omp barrier`, and the one that ends a region) makes a futex_wake
// system call each time, whether or not a thread sleeps, and on these VMs a system call costs
// about a microsecond: 1.1 us per barrier on two threads, against 0.05-0.1 us for this one
// (docs/performance.md, twenty-third round). The force loop meets one at every step.
// Past a spin budget a waiting thread yields its CPU, so that a team larger than the machine
// (threads sharing CPUs) still moves on instead of spinning out each time slice. Such a team
// yields almost at once: the thread it waits for may be the one its spinning keeps off a CPU
// (3 threads on 2 vCPUs, `run --repeatable`: 72 s against 45 s before the plain steps met four
// barriers a step instead of two and a region; docs/performance.md, twenty-fourth round).

#include <atomic>
#include <omp.h>
#include <cstdint>
#include <thread>
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace mm::sim {

class alignas(64) TeamBarrier {
 public:
  TeamBarrier() = default;
  // A copy is a new barrier: its state means something only inside a region.
  TeamBarrier(const TeamBarrier&) noexcept {}
  TeamBarrier& operator=(const TeamBarrier&) noexcept { return *this; }

  // Every thread of a team of `team` calls this; none returns before all have called it, and
  // each sees every write the others made before their call.
  void wait(int team) {
    if (team <= 1) return;
    // The generation is read before arriving: the last to arrive can only advance it after this.
    const std::uint32_t generation = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == static_cast<std::uint32_t>(team)) {
      arrived_.store(0, std::memory_order_relaxed);  // before the release: the next round counts anew
      generation_.store(generation + 1, std::memory_order_release);
      return;
    }
    const std::uint32_t budget = team > cpus() ? kSpinsSharingCpus : kSpins;
    for (std::uint32_t spins = 0; generation_.load(std::memory_order_acquire) == generation; ++spins) {
      if (spins < budget) pause();
      else std::this_thread::yield();
    }
  }

 private:
  // ~0.1-0.5 ms of pauses: far longer than the imbalance of a step between two threads
  static constexpr std::uint32_t kSpins = 1u << 14;
  static constexpr std::uint32_t kSpinsSharingCpus = 1u << 6;
  static int cpus() {
    static const int count = omp_get_num_procs();  // the CPUs this process may run on
    return count;
  }
  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    _mm_pause();
#endif
  }
  alignas(64) std::atomic<std::uint32_t> arrived_{0};
  std::atomic<std::uint32_t> generation_{0};
};

}  // namespace mm::sim
