#include "sim/engine/thread_choice.hpp"

#include <algorithm>
#include <cmath>

namespace mm::sim {

namespace {
// A window (of a trial or of the watch) spans kWindowSeconds at least: long against the OS's time
// slices (a few ms), so that a thread whose CPU is shared shows its stalls in every window.
bool window_full(std::int64_t steps, double seconds) {
  return steps >= ThreadChoice::kWindowSteps && seconds >= ThreadChoice::kWindowSeconds;
}
}  // namespace

double ThreadChoice::mean(int c) const { return seconds_[c] / static_cast<double>(timed_[c]); }

int ThreadChoice::threads(int allowed, double entries_per_particle) {
  if (!adaptive || allowed <= 1) {
    // A trial needs both counts; one cut short by a dilute state starts again when threads can
    // run (its countdown has run out).
    in_trial_ = false;
    timed_step_ = false;
    restart_watch();  // a window of the watch spans one state
    allowed_ = allowed;
    if (allowed > 1) ++steps_on_threads_;
    return allowed;
  }
  allowed_ = allowed;
  if (!in_trial_) {
    ++steps_since_trial_;
    const bool changed = retry_ || (entries_at_trial_ > 0.0 && std::abs(entries_per_particle - entries_at_trial_) >
                                                                   kEntriesChange * entries_at_trial_);
    // A new state is tried early, but no earlier than the last trial's cost allows; threads that
    // have become slower than one thread was, at once.
    if (--steps_to_trial_ < 0 || watch_alarm_ || (changed && steps_since_trial_ >= cost_gap_))
      start_trial(entries_per_particle);
  }
  const int threads = in_trial_ ? window_threads() : one_ ? 1 : allowed;
  last_entries_ = entries_per_particle;
  if (in_trial_) timed_step_ = step_in_window_ >= kSkippedSteps;
  else if (threads > 1 && trials_ > 0) timed_step_ = watch_skip_ > 0 ? (--watch_skip_, false) : true;
  else timed_step_ = false;
  ++(threads > 1 ? steps_on_threads_ : steps_on_one_);
  return threads;
}

void ThreadChoice::start_trial(double entries_per_particle) {
  in_trial_ = true;
  window_ = 0;
  step_in_window_ = 0;
  window_timed_ = 0;
  window_seconds_ = 0.0;
  retry_ = false;
  watch_alarm_ = false;
  pair_wins_ = {0, 0};
  entries_at_trial_ = entries_per_particle;
  seconds_ = {0.0, 0.0};
  timed_ = {0, 0};
  steps_ = {0, 0};
}

// One thread first, so that a window on the threads can be cut short against it (step_done).
int ThreadChoice::window_threads() const { return window_ % 2 == 0 ? 1 : allowed_; }

void ThreadChoice::restart_watch() {
  watch_seconds_ = 0.0;
  watch_steps_ = 0;
}

void ThreadChoice::watch(double seconds) {
  watch_seconds_ += seconds;
  ++watch_steps_;
  if (!window_full(watch_steps_, watch_seconds_)) return;
  const double mean = watch_seconds_ / static_cast<double>(watch_steps_);
  restart_watch();
  // per list entry: a packing that densifies costs more a step on any count
  const double scale = entries_at_trial_ > 0.0 && last_entries_ > 0.0 ? last_entries_ / entries_at_trial_ : 1.0;
  if (mean > kClearRatio * means_[1] * scale) watch_alarm_ = true;
}

void ThreadChoice::step_done(double seconds, bool typical) {
  if (!in_trial_) {
    if (timed_step_ && typical) watch(seconds);
    return;
  }
  const int c = window_threads() == 1 ? 1 : 0;
  ++steps_[c];
  if (timed_step_ && typical) {
    seconds_[c] += seconds;
    ++timed_[c];
    ++window_timed_;
    window_seconds_ += seconds;
  }
  ++step_in_window_;
  // A window already kClearRatio slower a step than the other count, and longer than a whole
  // window of it, has lost: beside 4 busy processes one step on 2 threads took 30 ms, 16 steps
  // on one thread 13 ms.
  const int other = 1 - c;
  if (window_timed_ > 0 && timed_[other] > 0 &&
      window_seconds_ > kClearRatio * mean(other) * std::max<double>(window_timed_, kWindowSteps)) {
    decide(true);
    return;
  }
  if (!window_full(window_timed_, window_seconds_)) return;
  // Each window on the threads against the one-thread window before it.
  const double window_mean = window_seconds_ / static_cast<double>(window_timed_);
  if (c == 1) one_window_mean_ = window_mean;
  else ++pair_wins_[window_mean < one_window_mean_ ? 0 : 1];
  step_in_window_ = 0;
  window_timed_ = 0;
  window_seconds_ = 0.0;
  ++window_;
  // A count this much slower after a window of each loses without more windows (2 threads of a
  // dense state of 1.25e5 particles gain 1.55 x, of 5000 1.3 x).
  const bool clear = timed_[0] > 0 && timed_[1] > 0 &&
                     std::max(mean(0), mean(1)) > kClearRatio * std::min(mean(0), mean(1));
  if (window_ == 2 * kWindowsPerCount || clear) decide(clear);
}

void ThreadChoice::decide(bool clear) {
  in_trial_ = false;
  if (timed_[0] == 0 || timed_[1] == 0) {  // every step measured: nothing to compare
    steps_to_trial_ = interval_;
    return;
  }
  const double on_threads = mean(0), on_one = mean(1);
  // The other count must be kMargin faster on the whole and have won every pair of windows, or
  // have won clearly: under heavy load the windows scatter, and a wrong turn to the threads there
  // costs up to ~40 x a step for the interval, a wrong turn to one thread on an idle machine 1.3-1.7 x.
  const int pairs = pair_wins_[0] + pair_wins_[1];
  const bool threads_won = clear || (pairs > 0 && pair_wins_[0] == pairs);
  const bool one_won = clear || (pairs > 0 && pair_wins_[1] == pairs);
  bool one = one_;
  if (!one_ && one_won && on_one < (1.0 - kMargin) * on_threads) one = true;
  else if (one_ && threads_won && on_threads < (1.0 - kMargin) * on_one) one = false;
  // Further apart while trials confirm the choice; back to the first interval when it changes.
  interval_ = (one == one_ && trials_ > 0) ? std::min(2 * interval_, kLongestInterval) : kFirstInterval;
  one_ = one;
  // The trial ran the losing count for its windows: as many steps lost as that cost over the
  // winner's, which the interval then makes at most kTrialShare of the time.
  const double winner = one ? on_one : on_threads, loser = one ? on_threads : on_one;
  const double lost_steps = static_cast<double>(steps_[one ? 0 : 1]) * std::max(0.0, loser - winner) / winner;
  const std::int64_t trial_steps = steps_[0] + steps_[1];
  cost_gap_ = static_cast<std::int64_t>(lost_steps / kTrialShare);
  steps_to_trial_ = std::max({interval_, cost_gap_, 10 * trial_steps});
  steps_since_trial_ = 0;
  restart_watch();
  watch_skip_ = kSkippedSteps;
  means_ = {on_threads, on_one};
  ++trials_;
}

}  // namespace mm::sim
