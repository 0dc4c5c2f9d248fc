// No lost data: a run stopped (library API, SIGTERM path) or killed with SIGKILL at random moments
// and resumed from its checkpoint ends with exactly the files of an uninterrupted run; damaged
// checkpoints, checkpoints of another scene and misuse of --resume are refused clearly.
#include <gtest/gtest.h>
#include <omp.h>

#include <csignal>
#include <cstring>
#include <random>
#include <thread>

#include <fmt/ranges.h>

#include "checkpoint_test_util.hpp"
#include "coarse/io/h5md_reader.hpp"
#include "csv_rows.hpp"
#include "sim/engine/checkpoint_file.hpp"
#include "sim/engine/scene_runner.hpp"
#include "sim/scene/scene.hpp"
#include "../common/temp_path.hpp"

using namespace mm::sim;
namespace fs = std::filesystem;
using mm::sim::test::expect_same_run;
using mm::sim::test::file_text;
using mm::sim::test::scene_text;
using mm::sim::test::write_text;

namespace {

RunOptions quiet(const fs::path& dir) { return {dir.string(), false, false}; }

// Step of the last row of each phase in a finished run's observables.csv.
std::vector<std::int64_t> phase_ends(const fs::path& dir) {
  std::vector<std::int64_t> ends;
  for (const auto& r : test::read_csv_rows((dir / "observables.csv").string())) {
    const std::size_t ph = std::stoul(r.at("phase"));
    if (ends.size() <= ph) ends.resize(ph + 1);
    ends[ph] = std::stoll(r.at("step"));
  }
  return ends;
}

std::string error_of(const Scene& scene, const RunOptions& options) {
  try {
    run_scene(scene, options);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

// The per-phase summary (what a benchmark times one phase by): the phases this call ran, in
// order from `first_phase`, their steps adding up to the call's, each timed, and their builds
// within the call's (which also counts the builds before the first step).
void expect_phases_add_up(const Scene& scene, const RunSummary& s, std::size_t first_phase) {
  ASSERT_FALSE(s.phases.empty());
  std::int64_t steps = 0;
  std::size_t builds = 0;
  for (std::size_t k = 0; k < s.phases.size(); ++k) {
    EXPECT_EQ(s.phases[k].index, first_phase + k);
    ASSERT_LT(s.phases[k].index, scene.protocol.size());
    EXPECT_EQ(s.phases[k].kind, scene.protocol[s.phases[k].index].name());
    EXPECT_GT(s.phases[k].steps, 0);
    EXPECT_GT(s.phases[k].wall_seconds, 0.0);
    EXPECT_LE(s.phases[k].wall_seconds, s.wall_seconds);
    steps += s.phases[k].steps;
    builds += s.phases[k].neighbor_builds;
  }
  EXPECT_EQ(steps, s.steps);
  EXPECT_LE(builds, s.neighbor_builds);
}

// (a) and (d): stops at awkward moments (mid-phase between outputs, on an output + snapshot +
// checkpoint step, at the last step of a phase, in the last phase), each resumed; a stale
// checkpoint.tmp is in the way once. Frictional and frictionless, plastic and adhesive.
TEST(CheckpointResume, StoppedAndResumedRunEqualsTheUninterruptedOneBitForBit) {
  // The scenes' default two-level list, whose candidates the checkpoint does not store, and one list.
  for (const auto& [mu, one_level] : {std::pair{0.0, false}, {0.5, false}, {0.5, true}}) {
    SCOPED_TRACE(fmt::format("mu {} one level {}", mu, one_level));
    const mm::test::TempDir tmp("mm_ckpt_stop");
    std::string text = scene_text(mu, 200, 20.0, 600);
    if (one_level) text.replace(text.find("dt = 0.0037\n"), 12, "dt = 0.0037\nskin = 0.3\ncandidate_skin = 0\n");
    write_text(tmp.path() / "scene.toml", text);
    const Scene scene = read_scene((tmp.path() / "scene.toml").string());
    const fs::path ref = tmp.path() / "ref", run = tmp.path() / "run";
    const RunSummary whole = run_scene(scene, quiet(ref));
    EXPECT_FALSE(whole.interrupted);
    const auto ends = phase_ends(ref);
    ASSERT_EQ(ends.size(), 3u);
    expect_phases_add_up(scene, whole, 0);
    ASSERT_EQ(whole.phases.size(), 3u);
    const std::vector<std::int64_t> stops = {2345, 3000, ends[0], ends[1] + 77};
    std::int64_t resumed_from = -1;
    for (std::size_t i = 0; i <= stops.size(); ++i) {
      RunOptions o = quiet(run);
      o.resume = i > 0;
      o.stop_at_step = i < stops.size() ? stops[i] : 0;
      if (i == 2) write_text(run / "checkpoint.tmp", "half-written garbage from a killed write");
      const RunSummary s = run_scene(scene, o);
      EXPECT_EQ(s.resumed_from_step, resumed_from);
      EXPECT_EQ(s.interrupted, i < stops.size());
      if (i == 2) {
        EXPECT_FALSE(fs::exists(run / "checkpoint.tmp"));  // replaced by a real write
      }
      // a resumed call's first phase is the one its checkpoint stopped in
      const std::size_t first_phase = i == 0 ? 0 : stops[i - 1] < ends[0] ? 0 : stops[i - 1] < ends[1] ? 1 : 2;
      expect_phases_add_up(scene, s, first_phase);
      if (i < stops.size()) resumed_from = stops[i];
    }
    expect_same_run(ref, run);
  }
}

// (b): the real program killed with SIGKILL at random moments (fixed seed; once SIGTERM instead),
// resumed each time.
// After each kill trajectory.h5 opens and holds every frame of its last flush, each equal to the
// uninterrupted run's frame, and the checkpoint it leaves is resumable.
TEST(CheckpointResume, SigkillAtRandomMomentsThenResumeGivesTheUninterruptedRun) {
  const mm::test::TempDir tmp("mm_ckpt_kill");
  const fs::path scene = tmp.path() / "scene.toml", ref = tmp.path() / "ref", run = tmp.path() / "run";
  write_text(scene, scene_text(0.5, 250, 50.0, 500));
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(test::run_program(scene, ref), 0) << file_text(ref.string() + ".log");
  const double whole_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const mm::coarse::H5mdReader ref_reader((ref / "trajectory.h5").string());
  const std::vector<std::int64_t> ref_steps = ref_reader.steps();

  // Kill times scale with this machine's speed: four kills within about one whole run's time.
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<double> delay_ms(0.08 * whole_ms, 0.25 * whole_ms);
  int kills = 0, resumes = 0;
  std::vector<std::int64_t> checkpoint_steps;
  bool finished = false;
  // A kill that left the same checkpoint as the kill before found the machine slower than the
  // reference run did (a loaded machine, ASan): the next waits twice as long, so that the kills
  // still spread over the run (checked below). (A kill before the first checkpoint is not one:
  // the first delay often lands in the start-up, and stretching from there overshot the run's end.)
  double stretch = 1.0;
  for (int attempt = 0; attempt < 4 && !finished; ++attempt) {
    const bool resume = fs::exists(run / "checkpoint.mmck");
    resumes += resume;
    const pid_t child = test::start_run(scene, run, resume ? "--resume" : (attempt ? "--overwrite" : nullptr));
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(1000 * stretch * delay_ms(rng))));
    const bool term = attempt == 1;  // once SIGTERM: a clean stop, checkpointed, exit code 1
    kill(child, term ? SIGTERM : SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    if (term) {
      ASSERT_TRUE(WIFEXITED(status));
      ASSERT_EQ(WEXITSTATUS(status), 1) << file_text(run.string() + ".log");
      EXPECT_NE(file_text(run.string() + ".log").find("stopped by a signal"), std::string::npos);
    } else if (WIFEXITED(status)) {  // ended before the kill
      ASSERT_EQ(WEXITSTATUS(status), 0) << file_text(run.string() + ".log");
      finished = true;
      break;
    } else {
      ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    }
    ++kills;
    if (!fs::exists(run / "checkpoint.mmck")) continue;  // killed while starting: nothing to check
    // The checkpoint's frames were flushed before it was written: all of them must be there.
    const CheckpointReader checkpoint(run / "checkpoint.mmck");
    const auto frames_at_checkpoint = checkpoint.scalar<std::uint64_t>("output.frames");
    checkpoint_steps.push_back(checkpoint.scalar<std::int64_t>("system.step"));
    if (checkpoint_steps.size() >= 2 && checkpoint_steps.back() == checkpoint_steps[checkpoint_steps.size() - 2])
      stretch *= 2.0;
    const mm::coarse::H5mdReader reader((run / "trajectory.h5").string());
    EXPECT_GE(reader.frame_count(), frames_at_checkpoint);
    ASSERT_LE(reader.frame_count(), ref_steps.size());
    // After SIGTERM the last frame may be the stop's own (one step after the checkpoint; a
    // resume drops it); every other frame is the uninterrupted run's.
    std::size_t same = reader.frame_count();
    if (term && reader.read_frame(same - 1, false).step == checkpoint_steps.back() + 1) --same;
    EXPECT_GE(same, frames_at_checkpoint);
    for (std::size_t f = 0; f < same; ++f) {
      const mm::coarse::Snapshot a = reader.read_frame(f), b = ref_reader.read_frame(f);
      EXPECT_EQ(a.step, b.step);
      EXPECT_TRUE(a.particles.position == b.particles.position) << "frame " << f;
      ASSERT_TRUE(a.contacts && b.contacts);
      EXPECT_TRUE(a.contacts->force == b.contacts->force) << "frame " << f;
    }
    // The flushed observable rows: at least the checkpoint's, each the uninterrupted run's.
    const auto p = reader.read_observable("p"), p_ref = ref_reader.read_observable("p");
    EXPECT_GE(p.step.size(), checkpoint.scalar<std::uint64_t>("output.csv_rows"));
    for (std::size_t r = 0; r < p.step.size() && r < p_ref.step.size(); ++r)
      if (p.step[r] <= checkpoint_steps.back()) {
        EXPECT_EQ(p.step[r], p_ref.step[r]);
        EXPECT_EQ(p.value[r], p_ref.value[r]);
      }
  }
  if (!finished) {
    const bool resume = fs::exists(run / "checkpoint.mmck");
    resumes += resume;
    ASSERT_EQ(test::run_program(scene, run, resume ? "--resume" : "--overwrite"), 0)
        << file_text(run.string() + ".log");
  }
  EXPECT_GE(kills, 3);
  EXPECT_GE(resumes, 3);
  const std::string log = file_text(run.string() + ".log");
  EXPECT_NE(log.find("resumed from the checkpoint at step"), std::string::npos) << log;
  // A resume never leaves an older checkpoint than the one it started from, and the kills spread
  // over the run: the last checkpoint is later than the first. (Two kills may land before the
  // same checkpoint when a resumed run starts slowly, as under ASan on a loaded machine: that is
  // not a fault, so consecutive checkpoints may be equal; the next kill then waits longer.)
  for (std::size_t i = 1; i < checkpoint_steps.size(); ++i)
    EXPECT_GE(checkpoint_steps[i], checkpoint_steps[i - 1]) << "kill " << i;
  if (checkpoint_steps.size() >= 2) {
    EXPECT_GT(checkpoint_steps.back(), checkpoint_steps.front());
  }
  RecordProperty("checkpoint_steps_after_kills", fmt::format("{}", fmt::join(checkpoint_steps, " ")));
  expect_same_run(ref, run);
}

// (c): what a resume refuses, with messages that name the file and the reason; nothing is changed.
TEST(CheckpointResume, DamagedForeignOrMissingCheckpointsAreRefusedClearly) {
  const mm::test::TempDir tmp("mm_ckpt_bad");
  write_text(tmp.path() / "scene.toml", scene_text(0.5, 200, 20.0, 600));
  write_text(tmp.path() / "other.toml", scene_text(0.5, 200, 20.0, 600, 8));  // another seed
  const Scene scene = read_scene((tmp.path() / "scene.toml").string());
  const Scene other = read_scene((tmp.path() / "other.toml").string());
  const fs::path run = tmp.path() / "run", ck = run / "checkpoint.mmck";
  RunOptions first = quiet(run);
  first.stop_at_step = 400;
  ASSERT_TRUE(run_scene(scene, first).interrupted);
  const std::string good = file_text(ck), csv = file_text(run / "observables.csv");
  RunOptions resume = quiet(run);
  resume.resume = true;
  resume.stop_at_step = 401;

  auto expect_refused = [&](const std::string& content, const std::string& what, const Scene& s) {
    write_text(ck, content);
    const std::string e = error_of(s, resume);
    EXPECT_NE(e.find(ck.string()), std::string::npos) << e;
    EXPECT_NE(e.find(what), std::string::npos) << e;
    EXPECT_EQ(file_text(run / "observables.csv"), csv);  // untouched
  };
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x10;
  expect_refused(flipped, "corrupt checkpoint (payload checksum", scene);
  expect_refused(good.substr(0, good.size() - 1000), "truncated checkpoint", scene);
  expect_refused(good.substr(0, 20), "truncated checkpoint", scene);
  expect_refused("garbage that is not a checkpoint at all, but long enough", "not a micromacro checkpoint", scene);
  expect_refused(good, "checkpoint of another scene", other);

  write_text(ck, good);  // the good one still resumes
  EXPECT_TRUE(run_scene(scene, resume).interrupted);

  fs::remove(ck);
  EXPECT_EQ(error_of(scene, resume), ck.string() + ": no checkpoint to resume from");
  RunOptions both = resume;
  both.overwrite = true;
  EXPECT_NE(error_of(scene, both).find("--resume and --overwrite together"), std::string::npos);
  write_text(ck, good);
  EXPECT_NE(error_of(scene, quiet(run)).find("refusing to overwrite"), std::string::npos);

  // The program reports the same, and fails.
  const fs::path cli = tmp.path() / "cli";
  EXPECT_NE(test::run_program(tmp.path() / "scene.toml", cli, "--resume"), 0);
  const std::string log = file_text(cli.string() + ".log");
  EXPECT_NE(log.find((cli / "checkpoint.mmck").string() + ": no checkpoint to resume from"), std::string::npos) << log;
}

TEST(CheckpointResume, CheckpointEveryIsAStepCountWithADefault) {
  const mm::test::TempDir tmp("mm_ckpt_key");
  const std::string text = scene_text(0.0, 10, 1.0, 0);
  write_text(tmp.path() / "a.toml", text);
  EXPECT_EQ(read_scene((tmp.path() / "a.toml").string()).output.checkpoint_every, 0);
  std::string without = text.substr(0, text.find("checkpoint_every"));
  write_text(tmp.path() / "b.toml", without);
  EXPECT_EQ(read_scene((tmp.path() / "b.toml").string()).output.checkpoint_every, 100000);
  write_text(tmp.path() / "c.toml", without + "checkpoint_every = -5\n");
  try {
    read_scene((tmp.path() / "c.toml").string());
    FAIL() << "accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint_every"), std::string::npos) << e.what();
  }
}

// A checkpoint's list skin that the scene no longer gives (a scene without `skin` took 0.3 before
// the two-level default) is refused with both values and what to do, before anything is written.
TEST(CheckpointResume, ASkinOtherThanTheCheckpointsIsRefusedWithBothValues) {
  const mm::test::TempDir tmp("mm_ckpt_skin");
  write_text(tmp.path() / "scene.toml", scene_text(0.5, 200, 20.0, 600));
  Scene scene = read_scene((tmp.path() / "scene.toml").string());
  RunOptions o = quiet(tmp.path() / "run");
  o.stop_at_step = 700;
  run_scene(scene, o);
  const std::string csv = file_text(tmp.path() / "run" / "observables.csv");
  scene.integration.skin = 0.3;  // as the scene's default was
  scene.integration.candidate_skin = 0.7;
  o.resume = true;
  o.stop_at_step = 0;
  const std::string e = error_of(scene, o);
  EXPECT_NE(e.find("skin 0.1, friction"), std::string::npos) << e;
  EXPECT_NE(e.find("skin 0.3, friction"), std::string::npos) << e;
  EXPECT_NE(e.find("start afresh"), std::string::npos) << e;
  EXPECT_EQ(file_text(tmp.path() / "run" / "observables.csv"), csv);  // nothing written
}

// 2000 particles: from kThreadedParticles the numbering packs the threads' border at the first
// rebuild with a list (System::evaluate_forces), once; a resumed run must know it did.
// One thread: on more the sums (pressure, energies) differ at round-off by design (--repeatable).
TEST(CheckpointResume, AResumedStateForThreadsEqualsTheUninterruptedRunBitForBit) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const mm::test::TempDir tmp("mm_ckpt_threads");
  write_text(tmp.path() / "scene.toml", scene_text(0.5, 2000, 5.0, 400));
  const Scene scene = read_scene((tmp.path() / "scene.toml").string());
  const fs::path ref = tmp.path() / "ref", run = tmp.path() / "run";
  run_scene(scene, quiet(ref));
  const auto ends = phase_ends(ref);
  ASSERT_EQ(ends.size(), 3u);
  const std::vector<std::int64_t> stops = {ends[0] + 50, ends[1] + 77};
  for (std::size_t i = 0; i <= stops.size(); ++i) {
    RunOptions o = quiet(run);
    o.resume = i > 0;
    o.stop_at_step = i < stops.size() ? stops[i] : 0;
    run_scene(scene, o);
  }
  omp_set_num_threads(saved);
  expect_same_run(ref, run);
}
