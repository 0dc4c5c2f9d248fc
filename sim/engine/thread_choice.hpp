#pragma once
// Whether a step runs on OpenMP's threads or on one, chosen by timing both now and then. Threads
// can run a step's neighbour build, force loop and integrator from kThreadedParticles
// (force_loop_threads); whether they pay depends on the state and on what no rule can see. On these 2-vCPU machines two threads gave
// 1.3-1.7 x on a dense 5000-particle state when the host placed the vCPUs well, and were
// 1.3-1.9 x slower than one thread beside one other busy process, 22-27 x slower beside 4-10
// (docs/performance.md, nineteenth round). The forces,
// and so the trajectory, are the same bit for bit on any thread count (thread_split.hpp); only
// the per-thread sums (pressure, energies) differ at round-off, so `run --repeatable` turns the
// choice off (System::set_adaptive_threads).
//
// A trial alternates windows of steps on the threads and on one thread and keeps the count with
// the shorter mean step. The mean, not the median: a thread whose CPU the OS shares with another
// process stalls for a time slice every few ms, and those stalls are the cost (beside a busy loop
// the median step on 2 threads was 166 us against 219 on one, and the run took 2.5 x as long).
// Windows are long against the time slices; steps that measure the observables, slower on either
// count, are not compared. Trials repeat, further apart while they confirm the choice, and early
// when the state's list entries per particle have changed by a quarter (a packing that densifies
// gains more from threads). A trial costs at most kTrialShare of the time it governs. Between
// trials the steps on the threads are timed as well, and a trial comes at once when they run
// slower than one thread did (a process that starts beside the run).

#include <array>
#include <cstdint>

namespace mm::sim {

class ThreadChoice {
 public:
  static constexpr int kWindowSteps = 16;     // timed steps of one count at least, then the other
  static constexpr double kWindowSeconds = 0.02;  // and as many as take this long
  static constexpr int kSkippedSteps = 2;     // of each window, untimed: caches move to the new count
  static constexpr int kWindowsPerCount = 3;  // alternated: a drift of the machine's speed cancels
  // before the first trial (caches and list warm up); short, since on a loaded machine every
  // step on threads before it may stall for a time slice (20-40 ms beside 4 busy processes)
  static constexpr std::int64_t kSettleSteps = 32;
  static constexpr std::int64_t kFirstInterval = 2048, kLongestInterval = 32768;  // steps between trials
  static constexpr double kTrialShare = 0.02;
  // The other count must be this much faster for settled steps to switch to it (trials of
  // near-equal counts scatter by a few %).
  static constexpr double kMargin = 0.05;
  static constexpr double kEntriesChange = 0.25;
  static constexpr double kClearRatio = 1.25;  // a count this much slower loses the trial at once

  // Off: threads() returns `allowed`, and nothing is timed.
  bool adaptive = true;

  // The threads for the next step: `allowed` (OpenMP's, where the particles are enough for
  // threads) or 1. `entries_per_particle` of the current neighbour list.
  int threads(int allowed, double entries_per_particle);
  // Whether the step about to run (the one threads() was just asked for) is to be timed.
  bool timing() const { return timed_step_; }
  // After every step: it took `seconds` (read only when timing() was true before it). `typical`
  // is false for a step that also measured the observables, slower and not compared.
  void step_done(double seconds, bool typical);

  // The particles were renumbered with the threads' border packed (interface_first) where it was
  // not: threads pay more from now on, so the next trial comes early. Measured on the benchmark
  // scene: as it became dense (3 entries per particle, the rule then), before that renumbering, 2 threads took 189 us
  // a step against 157 on one; after it, 143 against 184.
  void border_packed() { retry_ = true; }
  // What the last trial decided: the threads of settled steps (0 before any trial).
  int chosen() const { return trials_ == 0 ? 0 : one_ ? 1 : allowed_; }
  std::int64_t trials() const { return trials_; }
  // The mean steps of the last trial, seconds: [0] on the threads, [1] on one thread.
  const std::array<double, 2>& last_means() const { return means_; }
  // Steps until the next trial.
  std::int64_t steps_to_trial() const { return steps_to_trial_; }
  // Of the steps threads could run (allowed > 1), how many did and how many ran on one thread.
  std::int64_t steps_on_threads() const { return steps_on_threads_; }
  std::int64_t steps_on_one() const { return steps_on_one_; }

 private:
  void start_trial(double entries_per_particle);
  void decide(bool clear);
  void watch(double seconds);
  void restart_watch();  // an empty window of the watch
  int window_threads() const;
  double mean(int c) const;  // the trial's mean timed step: 0 on the threads, 1 on one thread

  int allowed_ = 1;   // the threads allowed at the last step
  bool one_ = false;  // settled steps run on one thread (else on `allowed_`)
  bool in_trial_ = false;
  int window_ = 0, step_in_window_ = 0, window_timed_ = 0;
  double window_seconds_ = 0.0;
  bool retry_ = false;  // border_packed() since the last trial
  std::int64_t steps_to_trial_ = kSettleSteps, interval_ = kFirstInterval, trials_ = 0;
  std::int64_t steps_on_threads_ = 0, steps_on_one_ = 0;
  // steps since the last trial, and how many its cost asks for before a new state's trial
  std::int64_t steps_since_trial_ = 0, cost_gap_ = 0;
  double entries_at_trial_ = 0.0;
  // of the trial, [0] on the threads, [1] on one thread: seconds of the timed steps, their
  // number, and all steps
  std::array<double, 2> seconds_{0.0, 0.0};
  std::array<std::int64_t, 2> timed_{0, 0}, steps_{0, 0};
  std::array<double, 2> means_{0.0, 0.0};
  double one_window_mean_ = 0.0;          // of the trial's last window on one thread
  std::array<int, 2> pair_wins_{0, 0};    // pairs of windows won by the threads [0], by one [1]
  bool timed_step_ = false;  // timing()
  // Settled on the threads, their steps are timed too, in windows like a trial's (a clock read
  // a step: ~25 ns against 30 us and more): kClearRatio slower per list entry than the last
  // trial's one thread, and a trial comes at once (another process has come).
  double watch_seconds_ = 0.0, last_entries_ = 0.0;
  std::int64_t watch_steps_ = 0;
  int watch_skip_ = 0;
  bool watch_alarm_ = false;
};

}  // namespace mm::sim
