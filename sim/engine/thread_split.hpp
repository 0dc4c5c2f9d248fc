#pragma once
// How the force loop's threads share the particles so that any thread count gives the forces of
// one thread bit for bit. Thread t takes rows rows_at[t] .. rows_at[t + 1] of the half list and
// adds to those particles and to their neighbours (j > i). A particle's contributions must
// arrive in list order, as one thread makes them: the lowest thread that adds to a particle
// ("first") starts it at the background drag and adds directly; higher threads defer what they
// add to it (ForceTarget::defer) and add it afterwards, thread by thread. With the spatial sort's
// interface_first the deferred part is only the particles at the border between two threads.
// The forces do not depend on where the rows are cut (`share`), so from kBalancedParticles the
// cut follows the threads' measured speed: these vCPUs differ by up to ~30-40 % at times, the
// worker's entries have cost up to 17 % more at 1.25e5, and an equal cut makes the faster
// thread wait for the slower at every step. Internal to contact_forces.cpp.

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "sim/engine/force_rows.hpp"
#include "sim/engine/neighbor_list.hpp"

namespace mm::sim {

// From this many particles the cut follows the threads' speed (ThreadSplit::balance). A cut off
// the spatial sort's interface (interface_first) spreads the border over lines both threads
// write, which the nineteenth round found to cost more than the balance gained at N = 5000, and
// so balanced only from 20 000. With the drift in the force loop's region and its spinning
// barrier (twenty-third round) the balance no longer loses there: on the benchmark scene and on
// a compression of the paper's law, both at N = 5000, 2 threads balanced were as fast as with
// equal shares while the vCPUs ran alike, and 4-9 % faster while they did not. At 2500 it made
// no difference either way, and it stays off below 5000.
inline constexpr std::size_t kBalancedParticles = 5000;

struct ThreadSplit {
  std::uint64_t revision = 0;  // of the list it was derived from (NeighborList::revision)
  int parts = 0;
  // of the list's entries, per thread (sum 1): equal at first, kept if it has `parts` values
  std::vector<double> share;
  // Whether update() moves the cut to the measured speeds (record()), from `balance_from`
  // particles. Off, the cut stays at `share`, and a run's per-thread sums (the virial, the
  // dissipation) repeat to the last bit.
  bool balance = true;
  std::size_t balance_from = kBalancedParticles;
  std::vector<std::size_t> rows_at;  // thread t takes rows [rows_at[t], rows_at[t + 1])
  std::vector<std::uint16_t> first;  // per particle, the lowest thread that adds to it
  // per thread, the runs [begin, end) of particles it adds to first: it starts them at the drag
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> first_runs;

  // Derives the above for `parts` threads, unless it already holds for this list's entries. For
  // a new list, and with `balance`, first sets `share` from what record() measured since the
  // last cut.
  void update(const NeighborList& list, int parts);
  // Whether the cut of a list of `particles` rows follows record()'s measurements; the force
  // loop times its threads only then.
  bool balances(std::size_t particles) const { return balance && particles >= balance_from; }
  // Thread t took its `entries` list entries in `seconds` (its rows, one force evaluation).
  void record(int t, double seconds, std::size_t entries) { busy[t].add(seconds, entries); }
  // Whether rows_at is the cut for this list and thread count.
  bool holds_for(const NeighborList& list, int threads) const {
    return revision == list.revision() && parts == threads && rows_at.size() == static_cast<std::size_t>(threads) + 1;
  }

  // The measurements since the last cut, per thread on lines of its own: each thread writes its
  // own. The same cut gives a thread the same entries at every evaluation.
  struct alignas(64) Busy {
    static constexpr std::size_t kSamples = 256;  // the last ones kept, for their median
    std::vector<double> seconds;
    std::size_t evaluations = 0;
    double entries = 0.0, total_seconds = 0.0;
    void add(double s, std::size_t e) {
      if (seconds.size() < kSamples) seconds.push_back(s);
      else seconds[evaluations % kSamples] = s;
      ++evaluations;
      entries = static_cast<double>(e);
      total_seconds += s;
    }
    void clear() {
      seconds.clear();
      evaluations = 0;
      entries = total_seconds = 0.0;
    }
  };
  std::vector<Busy> busy;

 private:
  void rebalance();
};

// Adds deferred contributions, in the order they were made.
template <bool Friction>
void add_deferred(const std::vector<DeferredAdd>& deferred, const ForceTarget& out) {
  for (const DeferredAdd& d : deferred) {
    out.fx[d.particle] += d.f[0];
    out.fy[d.particle] += d.f[1];
    out.fz[d.particle] += d.f[2];
    if constexpr (Friction) {
      out.tx[d.particle] += d.f[3];
      out.ty[d.particle] += d.f[4];
      out.tz[d.particle] += d.f[5];
    }
  }
}

}  // namespace mm::sim
