// ThreadChoice: the rule that runs a step on the threads or on one, on given step times (what the
// engine does with the choice, bit for bit, is in test_threads.cpp).
#include <gtest/gtest.h>

#include <functional>

#include "sim/engine/thread_choice.hpp"

using namespace mm::sim;

namespace {

constexpr int kThreads = 2;
using StepTime = std::function<double(int threads, int step)>;

// Runs `steps` steps, each taking seconds(threads, step) on the count the choice gives; returns
// how many ran on the threads.
int run(ThreadChoice& choice, int steps, const StepTime& seconds, double entries_per_particle = 4.0) {
  int on_threads = 0;
  for (int k = 0; k < steps; ++k) {
    const int t = choice.threads(kThreads, entries_per_particle);
    EXPECT_TRUE(t == 1 || t == kThreads);
    on_threads += t > 1;
    choice.step_done(choice.timing() ? seconds(t, k) : -1.0, true);
  }
  return on_threads;
}

// Runs steps until the next trial has decided; returns how many it took.
int run_to_next_decision(ThreadChoice& choice, const StepTime& seconds, double entries_per_particle = 4.0) {
  const std::int64_t trials = choice.trials();
  int steps = 0;
  const StepTime numbered = [&](int threads, int) { return seconds(threads, steps); };
  while (choice.trials() == trials && steps < 1000000) {
    run(choice, 1, numbered, entries_per_particle);
    ++steps;
  }
  return steps;
}

// Steps of a few ms, as of 1e5 particles: a window is then kWindowSteps timed steps.
double threads_slower(int threads, int) { return threads > 1 ? 2.0e-3 : 1.7e-3; }
double threads_faster(int threads, int) { return threads > 1 ? 1.7e-3 : 2.0e-3; }
constexpr int kWindow = ThreadChoice::kSkippedSteps + ThreadChoice::kWindowSteps;

}  // namespace

// Before any trial the rule by state holds (threads); the first trial, after kSettleSteps,
// finds one thread faster and settled steps run on one from then on.
TEST(ThreadChoice, SettlesOnOneThreadWhenItsStepsAreFaster) {
  ThreadChoice choice;
  EXPECT_EQ(run(choice, ThreadChoice::kSettleSteps, threads_slower), ThreadChoice::kSettleSteps);
  EXPECT_EQ(choice.trials(), 0);
  EXPECT_EQ(choice.chosen(), 0);
  // windows of kWindowSteps timed steps (they take the 20 ms of kWindowSeconds), alternated
  EXPECT_EQ(run_to_next_decision(choice, threads_slower), 2 * ThreadChoice::kWindowsPerCount * kWindow);
  EXPECT_EQ(choice.chosen(), 1);
  EXPECT_NEAR(choice.last_means()[0], 2.0e-3, 1e-15);
  EXPECT_NEAR(choice.last_means()[1], 1.7e-3, 1e-15);
  EXPECT_EQ(run(choice, 1000, threads_slower), 0);
  EXPECT_EQ(choice.steps_on_one(), ThreadChoice::kWindowsPerCount * kWindow + 1000);
}

// Short steps (a small system): a window lasts kWindowSeconds, so that it spans the OS's time
// slices whatever the step costs.
TEST(ThreadChoice, AWindowLastsItsSecondsAtLeast) {
  ThreadChoice choice;
  run(choice, ThreadChoice::kSettleSteps, threads_faster);
  auto short_steps = [](int threads, int) { return threads > 1 ? 85e-6 : 100e-6; };
  const int steps = run_to_next_decision(choice, short_steps);
  const int timed_per_window = static_cast<int>(ThreadChoice::kWindowSeconds / 85e-6 + 0.5) +
                               static_cast<int>(ThreadChoice::kWindowSeconds / 100e-6 + 0.5);
  EXPECT_NEAR(steps, ThreadChoice::kWindowsPerCount * (timed_per_window + 2 * ThreadChoice::kSkippedSteps), 6);
  EXPECT_EQ(choice.chosen(), kThreads);
}

// Trials that confirm the choice come further apart (up to kLongestInterval); one that finds the
// other count faster switches to it and starts the intervals again.
TEST(ThreadChoice, KeepsThreadsWhileFasterAndSwitchesWhenTheyStopBeing) {
  ThreadChoice choice;
  run(choice, ThreadChoice::kSettleSteps, threads_faster);
  run_to_next_decision(choice, threads_faster);
  ASSERT_EQ(choice.trials(), 1);
  EXPECT_EQ(choice.chosen(), kThreads);
  EXPECT_EQ(choice.steps_to_trial(), ThreadChoice::kFirstInterval);
  std::int64_t interval = ThreadChoice::kFirstInterval;
  for (int trial = 2; trial <= 7; ++trial) {
    EXPECT_EQ(run_to_next_decision(choice, threads_faster), interval + 2 * ThreadChoice::kWindowsPerCount * kWindow);
    ASSERT_EQ(choice.trials(), trial);
    interval = std::min(2 * interval, ThreadChoice::kLongestInterval);
    EXPECT_EQ(choice.steps_to_trial(), interval);
    EXPECT_EQ(choice.chosen(), kThreads);
  }
  EXPECT_EQ(interval, ThreadChoice::kLongestInterval);
  // another process takes a core: the next trial moves to one thread
  run_to_next_decision(choice, threads_slower);
  EXPECT_EQ(choice.chosen(), 1);
  EXPECT_EQ(choice.steps_to_trial(), ThreadChoice::kFirstInterval);
  // and back when it has gone
  run_to_next_decision(choice, threads_faster);
  EXPECT_EQ(choice.chosen(), kThreads);
}

// The mean step decides: a thread that stalls for a time slice every few steps (its CPU shared
// with another process) is slow, however fast its other steps; a single interruption is not.
// The other count must be kMargin faster to switch to, and faster in every pair of windows.
TEST(ThreadChoice, StallsCountAndSmallDifferencesLeaveTheThreads) {
  ThreadChoice shared;
  run(shared, ThreadChoice::kSettleSteps, threads_faster);
  // every 5th step on the threads 20 x slower: the median would still find them faster
  auto time_shared = [](int threads, int k) { return threads > 1 ? (k % 5 == 0 ? 24e-3 : 1.2e-3) : 2.0e-3; };
  run_to_next_decision(shared, time_shared);
  EXPECT_EQ(shared.chosen(), 1);

  ThreadChoice choice;
  run(choice, ThreadChoice::kSettleSteps, threads_faster);
  // one step on the threads interrupted for 20 ms
  int step = 0;
  auto interrupted = [&step](int threads, int) { return threads > 1 ? (++step == 10 ? 20e-3 : 1.2e-3) : 2.0e-3; };
  run_to_next_decision(choice, interrupted);
  ASSERT_EQ(step > 10, true);
  EXPECT_EQ(choice.chosen(), kThreads);
  // one thread 4 % faster: not enough to leave the threads
  auto close = [](int threads, int) { return threads > 1 ? 2.0e-3 : 1.92e-3; };
  run_to_next_decision(choice, close);
  EXPECT_EQ(choice.chosen(), kThreads);
  run_to_next_decision(choice, threads_slower);
  ASSERT_EQ(choice.chosen(), 1);
  // threads 4 % faster: not enough to come back
  auto barely = [](int threads, int) { return threads > 1 ? 1.92e-3 : 2.0e-3; };
  run_to_next_decision(choice, barely);
  EXPECT_EQ(choice.chosen(), 1);
  // threads 15 % faster on the whole, but slower in the first pair of windows (a loaded machine's
  // scatter): not enough either
  int window_step = 0;
  auto mixed = [&window_step](int threads, int) {
    ++window_step;
    if (threads == 1) return 2.0e-3;
    return window_step < 54 ? 2.1e-3 : 1.4e-3;  // timed steps 17-32 are its first window
  };
  run_to_next_decision(choice, mixed);
  EXPECT_LT(choice.last_means()[0], 0.9 * choice.last_means()[1]);
  EXPECT_EQ(choice.chosen(), 1);
  // 15 % faster in every pair: back to the threads
  auto faster = [](int threads, int) { return threads > 1 ? 1.7e-3 : 2.0e-3; };
  run_to_next_decision(choice, faster);
  EXPECT_EQ(choice.chosen(), kThreads);
}

// Settled on the threads, their steps are watched: another process that starts beside the run
// (here the threads' steps from 1.7 to 10 ms, one thread's at 2 ms) brings a trial within a
// window, not at the interval's end.
TEST(ThreadChoice, ALoadThatComesBetweenTrialsIsCaughtWithinAWindow) {
  ThreadChoice choice;
  run(choice, ThreadChoice::kSettleSteps, threads_faster);
  run_to_next_decision(choice, threads_faster);
  ASSERT_EQ(choice.chosen(), kThreads);
  ASSERT_EQ(choice.steps_to_trial(), ThreadChoice::kFirstInterval);
  run(choice, 500, threads_faster);  // watched, and as fast as in the trial: no alarm
  EXPECT_EQ(choice.trials(), 1);
  auto loaded = [](int threads, int) { return threads > 1 ? 10e-3 : 2.0e-3; };
  const int steps = run_to_next_decision(choice, loaded);
  EXPECT_LT(steps, 3 * kWindow);
  EXPECT_EQ(choice.chosen(), 1);
  // a denser state, slower a step for its entries, is not an alarm
  ThreadChoice dense;
  run(dense, ThreadChoice::kSettleSteps, threads_faster, 4.0);
  run_to_next_decision(dense, threads_faster, 4.0);
  // 2.6 ms is 1.3 x the trial's one thread, but 1.08 x per list entry
  auto denser = [](int threads, int) { return threads > 1 ? 2.6e-3 : 2.0e-3 * 1.2; };
  run(dense, 1000, denser, 4.0 * 1.2);
  EXPECT_EQ(dense.trials(), 1);
}

// Steps that measure the observables (slower) are not compared, and each window's first steps
// are not timed (the caches move to the new count).
TEST(ThreadChoice, MeasuringStepsAndEachWindowsFirstStepsAreNotTimed) {
  ThreadChoice choice;
  run(choice, ThreadChoice::kSettleSteps, threads_faster);
  int untimed = 0, steps = 0;
  while (choice.trials() == 0) {
    const int t = choice.threads(kThreads, 4.0);
    untimed += !choice.timing();
    // every 3rd step measures, and would make one thread 100 x faster
    const bool measuring = steps++ % 3 == 2;
    const double seconds = measuring ? (t > 1 ? 1.0 : 0.01) : threads_faster(t, 0);
    choice.step_done(choice.timing() ? seconds : -1.0, !measuring);
  }
  EXPECT_EQ(untimed, 2 * ThreadChoice::kWindowsPerCount * ThreadChoice::kSkippedSteps);
  EXPECT_EQ(choice.chosen(), kThreads);
  EXPECT_NEAR(choice.last_means()[0], 1.7e-3, 1e-15);
}

// A count kClearRatio slower a step, and longer than a whole window of the other, loses the
// trial there; when it is far slower (threads beside many busy processes: 22-27 x) the next trial
// waits long enough that trials cost at most kTrialShare of the time, even for a new state.
TEST(ThreadChoice, AFarSlowerCountLosesAtOnceAndIsTriedRarely) {
  ThreadChoice choice;
  auto loaded = [](int threads, int) { return threads > 1 ? 25 * 1.5e-3 : 1.5e-3; };
  run(choice, ThreadChoice::kSettleSteps, loaded);
  // a window on one thread, then one step of the threads' is enough
  EXPECT_EQ(run_to_next_decision(choice, loaded), kWindow + ThreadChoice::kSkippedSteps + 1);
  ASSERT_EQ(choice.chosen(), 1);
  const double lost = (ThreadChoice::kSkippedSteps + 1) * 24.0;  // in steps of one thread
  EXPECT_GE(static_cast<double>(choice.steps_to_trial()), lost / ThreadChoice::kTrialShare - 1);
  // a state twice as dense waits for that too
  const int waited = run_to_next_decision(choice, loaded, 8.0);
  EXPECT_GE(waited, lost / ThreadChoice::kTrialShare - 1);
  // 1.2 x slower: all the windows
  auto slower = [](int threads, int) { return threads > 1 ? 1.2 * 1.5e-3 : 1.5e-3; };
  EXPECT_EQ(run_to_next_decision(choice, slower, 8.0), static_cast<int>(choice.steps_to_trial()) +
                                                           2 * ThreadChoice::kWindowsPerCount * kWindow);
}

// A state that densifies by a quarter in list entries per particle, or a renumbering that packs
// the threads' border, is tried again at once (here the last trial's cost asks for ~480 steps
// before); a state without threads is never timed.
TEST(ThreadChoice, ANewStateIsTriedAtOnce) {
  ThreadChoice choice;
  run(choice, ThreadChoice::kSettleSteps, threads_slower, 3.2);
  run_to_next_decision(choice, threads_slower, 3.2);
  ASSERT_EQ(choice.chosen(), 1);
  run(choice, 1000, threads_slower, 3.2 * 1.2);  // a fifth denser: no trial
  EXPECT_EQ(choice.trials(), 1);
  const int trial = 2 * ThreadChoice::kWindowsPerCount * kWindow;
  EXPECT_EQ(run_to_next_decision(choice, threads_faster, 3.2 * 1.3), trial);
  EXPECT_EQ(choice.chosen(), kThreads);
  run(choice, 1000, threads_slower, 3.2 * 1.3);
  EXPECT_EQ(choice.trials(), 2);
  choice.border_packed();
  EXPECT_EQ(run_to_next_decision(choice, threads_slower, 3.2 * 1.3), trial);
  EXPECT_EQ(choice.chosen(), 1);
  // the state allows one thread only (too few particles): nothing is timed
  ThreadChoice serial;
  for (int k = 0; k < 2 * ThreadChoice::kSettleSteps + trial; ++k) {
    EXPECT_EQ(serial.threads(1, 4.0), 1);
    EXPECT_FALSE(serial.timing());
    serial.step_done(-1.0, true);
  }
  EXPECT_EQ(serial.trials(), 0);
  EXPECT_EQ(serial.steps_on_threads() + serial.steps_on_one(), 0);
  // nor are the steps of such a state between watched steps on the threads
  EXPECT_EQ(choice.chosen(), 1);
  run_to_next_decision(choice, threads_faster, 3.2 * 1.3);
  ASSERT_EQ(choice.chosen(), kThreads);
  run(choice, 5, threads_faster, 3.2 * 1.3);
  EXPECT_TRUE(choice.timing());
  for (int k = 0; k < 100; ++k) {
    EXPECT_EQ(choice.threads(1, 1.0), 1);
    EXPECT_FALSE(choice.timing());
    choice.step_done(1.0, true);  // 1 s a step there would raise the watch's alarm
  }
  const std::int64_t trials = choice.trials();
  run(choice, 200, threads_faster, 3.2 * 1.3);
  EXPECT_EQ(choice.trials(), trials);
}

// Off (`run --repeatable`), the rule by state decides every step and nothing is timed.
TEST(ThreadChoice, OffTheStateDecides) {
  ThreadChoice choice;
  choice.adaptive = false;
  for (int k = 0; k < ThreadChoice::kSettleSteps + 10 * kWindow; ++k) {
    EXPECT_EQ(choice.threads(kThreads, 4.0), kThreads);
    EXPECT_FALSE(choice.timing());
    choice.step_done(threads_slower(kThreads, k), true);
  }
  EXPECT_EQ(choice.trials(), 0);
}
