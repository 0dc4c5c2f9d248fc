#include "sim/engine/thread_choice.hpp"

#include <algorithm>
#include <cmath>

namespace mm::sim {

int ThreadChoice::threads(int allowed, double entries_per_particle) {
  if (!adaptive || allowed <= 1) {
    // A trial needs both counts; one cut short by a dilute state starts again when threads can
    // run (its countdown has run out).
    in_trial_ = false;
    allowed_ = allowed;
    if (allowed > 1) ++steps_on_threads_;
    return allowed;
  }
  allowed_ = allowed;
  if (!in_trial_) {
    const bool changed = entries_at_trial_ > 0.0 &&
                         std::abs(entries_per_particle - entries_at_trial_) > kEntriesChange * entries_at_trial_;
    if (changed || --steps_to_trial_ < 0) start_trial(entries_per_particle);
  }
  const int threads = in_trial_ ? window_threads() : one_ ? 1 : allowed;
  ++(threads > 1 ? steps_on_threads_ : steps_on_one_);
  return threads;
}

void ThreadChoice::start_trial(double entries_per_particle) {
  in_trial_ = true;
  window_ = 0;
  step_in_window_ = 0;
  window_timed_ = 0;
  window_seconds_ = 0.0;
  threads_first_ = !threads_first_;  // which count leads alternates from trial to trial
  entries_at_trial_ = entries_per_particle;
  seconds_ = {0.0, 0.0};
  timed_ = {0, 0};
  steps_ = {0, 0};
}

int ThreadChoice::window_threads() const { return (window_ % 2 == 0) == threads_first_ ? allowed_ : 1; }

void ThreadChoice::step_done(double seconds, bool typical) {
  if (!in_trial_) return;
  const int c = window_threads() == 1 ? 1 : 0;
  ++steps_[c];
  if (timing() && typical) {
    seconds_[c] += seconds;
    ++timed_[c];
    ++window_timed_;
    window_seconds_ += seconds;
  }
  ++step_in_window_;
  // A window spans kWindowSeconds at least: long against the OS's time slices (a few ms), so
  // that a thread whose CPU is shared shows its stalls in every window.
  if (window_timed_ < kWindowSteps || window_seconds_ < kWindowSeconds) return;
  step_in_window_ = 0;
  window_timed_ = 0;
  window_seconds_ = 0.0;
  ++window_;
  // A count this much slower after a window of each loses without more windows (beside 4 busy
  // processes a step on 2 threads took 30 ms against 0.43 ms on one; 2 threads of a dense state
  // of 1.25e5 particles gain 1.55 x, of 5000 1.3 x).
  const bool clear = timed_[0] > 0 && timed_[1] > 0 &&
                     std::max(seconds_[0] * timed_[1], seconds_[1] * timed_[0]) >
                         kClearRatio * std::min(seconds_[0] * timed_[1], seconds_[1] * timed_[0]);
  if (window_ == 2 * kWindowsPerCount || clear) decide();
}

void ThreadChoice::decide() {
  in_trial_ = false;
  if (timed_[0] == 0 || timed_[1] == 0) {  // every step measured: nothing to compare
    steps_to_trial_ = interval_;
    return;
  }
  const double on_threads = seconds_[0] / static_cast<double>(timed_[0]);
  const double on_one = seconds_[1] / static_cast<double>(timed_[1]);
  bool one = one_;
  if (!one_ && on_one < (1.0 - kMargin) * on_threads) one = true;
  else if (one_ && on_threads < on_one) one = false;
  // Further apart while trials confirm the choice; back to the first interval when it changes.
  interval_ = (one == one_ && trials_ > 0) ? std::min(2 * interval_, kLongestInterval) : kFirstInterval;
  one_ = one;
  // The trial ran the losing count for its windows: as many steps lost as that cost over the
  // winner's, which the interval then makes at most kTrialShare of the time.
  const double winner = one ? on_one : on_threads, loser = one ? on_threads : on_one;
  const double lost_steps = static_cast<double>(steps_[one ? 0 : 1]) * std::max(0.0, loser - winner) / winner;
  const std::int64_t trial_steps = steps_[0] + steps_[1];
  steps_to_trial_ = std::max({interval_, static_cast<std::int64_t>(lost_steps / kTrialShare), 10 * trial_steps});
  means_ = {on_threads, on_one};
  decided_ = one ? 1 : allowed_;
  ++trials_;
}

}  // namespace mm::sim
