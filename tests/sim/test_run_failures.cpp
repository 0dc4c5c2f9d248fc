// Runs that go wrong stop loudly and keep what they wrote: a NaN stops the run with a diagnostic,
// SIGTERM stops it after writing a final, complete snapshot.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <omp.h>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "coarse/io/h5md_reader.hpp"
#include "sim/engine/initial_packing.hpp"
#include "sim/engine/scene_runner.hpp"
#include "sim/engine/system.hpp"
#include "sim/scene/toml_table.hpp"
#include "../common/temp_path.hpp"

using namespace mm::sim;

TEST(RunFailures, ANanStopsTheRunNamingTheStepTheParticleAndItsContacts) {
  ParticleSpec spec;
  spec.count = 200;
  spec.initial_volume_fraction = 0.5;
  ContactParams params;
  InitialState init = random_packing(spec, true);
  System s(std::move(init.particles), init.box_length, params, 0.0037, 0.3);
  s.step();
  s.particles().vx[17] = std::nan("");
  try {
    for (int i = 0; i < 10; ++i) s.step();
    FAIL() << "no error";
  } catch (const NumericalError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("step 1"), std::string::npos) << m;
    EXPECT_NE(m.find("particle id 18"), std::string::npos) << m;
  }
}

// On threads each thread checks its own particles (the drift's): a NaN in the last thread's
// part stops the run as well, naming that particle.
TEST(RunFailures, ANanOnTheSecondThreadsParticlesStopsTheRunToo) {
  ParticleSpec spec;
  spec.count = 2500;  // from kThreadedParticles
  spec.initial_volume_fraction = 0.5;
  InitialState init = random_packing(spec, true);
  const int saved = omp_get_max_threads();
  omp_set_num_threads(2);
  System s(std::move(init.particles), init.box_length, ContactParams{}, 0.0037, 0.3, 40);
  s.set_adaptive_threads(false);  // every step on the threads
  for (int i = 0; i < 5; ++i) s.step();
  const std::size_t last = s.particles().size() - 1;
  const std::string id = "particle id " + std::to_string(s.particles().id[last]) + " ";
  s.particles().vx[last] = std::nan("");
  std::string message;
  try {
    for (int i = 0; i < 10; ++i) s.step();
  } catch (const NumericalError& e) {
    message = e.what();
  }
  omp_set_num_threads(saved);
  EXPECT_NE(message.find(id), std::string::npos) << message;
}

TEST(RunFailures, SigtermStopsAfterAFinalSnapshotThatMatchesTheLastObservables) {
  Scene scene;
  scene.path = "sigterm";
  scene.particles.count = 400;
  scene.contact.kc_over_k = 1.0;
  scene.integration.dt = 0.0037;
  Phase c;
  c.kind = PhaseKind::compress;
  c.to = 0.6;
  c.duration = 1e4;  // far longer than the test waits
  scene.protocol = {c};
  scene.output.observables_every = 500;
  scene.output.snapshots_every = 20000;
  const mm::test::TempDir dir("mm_sigterm");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      const RunSummary s = run_scene(scene, {dir.string(), false, false});
      _exit(s.interrupted ? 42 : 1);
    } catch (...) {
      _exit(2);
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(child, SIGTERM);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 42);
  const mm::coarse::H5mdReader reader((dir / "trajectory.h5").string());
  ASSERT_GE(reader.frame_count(), 2u);
  const mm::coarse::Snapshot last = reader.read_frame(reader.frame_count() - 1);
  EXPECT_GT(last.step, 1);
  ASSERT_TRUE(last.contacts.has_value());
  const auto steps = reader.read_observable("p").step;
  ASSERT_FALSE(steps.empty());
  EXPECT_EQ(steps.back(), last.step);
}

// A disk that fills up (here a file-size limit: the same failed write() as ENOSPC) stops the run
// with one line naming the file and the system's reason. It used to print ~9000 lines of HDF5's
// stacks and then segfault in HDF5's exit handler, which retried the file whose close had failed.
TEST(RunFailures, AFullDiskStopsTheRunWithOneMessageNotACrash) {
  const mm::test::TempDir dir("mm_full_disk");
  const std::filesystem::path scene = dir.path() / "scene.toml", out = dir.path() / "run",
                              log = dir.path() / "run.log";
  std::ofstream(scene) << R"([particles]
count = 100
radius_min = 0.5
radius_max = 1.5
density = 2000.0
seed = 3
initial_volume_fraction = 0.3

[contact]
k = 1.5e5
k1_over_k = 0.666
kc_over_k = 20.0
gamma_n = 1000.0
kt_over_k = 0.2866
mu_s = 0.5
gammat_over_gamma = 0.2
gammab_over_gamma = 0.15
gammabr_over_gamma = 0.03

[integration]
dt = 0.0037

[[protocol]]
kind = "compress"
to = 0.5
duration = 10.0

[output]
observables_every = 200
snapshots_every = 1000
)";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    signal(SIGXFSZ, SIG_IGN);  // a write past the limit then fails with EFBIG, as on a full disk
    const rlimit limit{600 * 1024, 600 * 1024};  // the trajectory outgrows it in ~4000 steps
    setrlimit(RLIMIT_FSIZE, &limit);
    execl(MM_BINARY, MM_BINARY, "run", scene.c_str(), "--out", out.c_str(), "--quiet", nullptr);
    _exit(127);
  }
  int status = 0;
  waitpid(child, &status, 0);
  std::stringstream text;
  text << std::ifstream(log).rdbuf();
  const std::string message = text.str();
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 1) << message;
  EXPECT_NE(message.find("micromacro: error: " + (out / "trajectory.h5").string()), std::string::npos) << message;
  EXPECT_NE(message.find("File too large"), std::string::npos) << message;
  EXPECT_EQ(message.find("HDF5-DIAG"), std::string::npos) << message.substr(0, 2000);
  EXPECT_LT(std::count(message.begin(), message.end(), '\n'), 3) << message.substr(0, 2000);
}

namespace {
// A short run of 200 particles whose folder the --overwrite tests run into again.
Scene earlier_run_scene() {
  Scene scene;
  scene.path = "earlier";
  scene.particles.count = 200;
  scene.integration.dt = 0.0037;
  Phase c;
  c.kind = PhaseKind::compress;
  c.to = 0.35;
  c.duration = 5.0;
  scene.protocol = {c};
  scene.output.observables_every = 200;
  return scene;
}

std::string file_bytes(const std::filesystem::path& path) {
  std::stringstream s;
  s << std::ifstream(path, std::ios::binary).rdbuf();
  return s.str();
}
}  // namespace

// --overwrite replaces an earlier run only once the new one can start: a first phase in the
// wrong direction used to fail after the earlier checkpoint, trajectory and observables were
// already gone.
TEST(RunFailures, AnOverwritingRunThatCannotStartLeavesTheEarlierRun) {
  const Scene scene = earlier_run_scene();
  const mm::test::TempDir dir("mm_overwrite_kept");
  RunOptions o;
  o.out_dir = dir.string();
  o.progress = false;
  run_scene(scene, o);
  const auto bytes = [&](const char* name) { return file_bytes(dir.path() / name); };
  const std::string csv = bytes("observables.csv"), h5 = bytes("trajectory.h5"), ck = bytes("checkpoint.mmck");
  ASSERT_FALSE(csv.empty());
  ASSERT_FALSE(ck.empty());
  Scene wrong = scene;
  wrong.protocol.front().to = 0.2;  // the packing starts at 0.3
  o.overwrite = true;
  try {
    run_scene(wrong, o);
    FAIL() << "expected the wrong direction to be refused";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("wrong direction"), std::string::npos) << e.what();
  }
  EXPECT_EQ(bytes("observables.csv"), csv);
  EXPECT_EQ(bytes("trajectory.h5"), h5);
  EXPECT_EQ(bytes("checkpoint.mmck"), ck);
}

// A scene that starts from the earlier run's trajectory, run with --overwrite into that run's
// folder, replaced the file it had read: the earlier run was gone, its frames with it.
TEST(RunFailures, AnOverwritingRunDoesNotReplaceItsOwnFromFile) {
  const Scene scene = earlier_run_scene();
  const mm::test::TempDir dir("mm_overwrite_from");
  RunOptions o;
  o.out_dir = dir.string();
  o.progress = false;
  run_scene(scene, o);
  const std::filesystem::path h5 = dir.path() / "trajectory.h5";
  const std::string before = file_bytes(h5);
  Scene next = scene;
  next.path = "next";
  next.particles.from = (dir.path() / "." / "trajectory.h5").string();
  next.protocol.front().kind = PhaseKind::relax;
  o.overwrite = true;
  try {
    run_scene(next, o);
    FAIL() << "expected the overwrite of the from file to be refused";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("is the earlier run's"), std::string::npos) << e.what();
  }
  EXPECT_EQ(file_bytes(h5), before);
  // Into another folder it runs.
  const mm::test::TempDir other("mm_overwrite_from_other");
  o.out_dir = other.string();
  EXPECT_NO_THROW(run_scene(next, o));
}

// A strain rate's steps are known only from the state: the run refuses them before it writes.
TEST(RunFailures, APhaseOfTooManyStepsFromItsStrainRateIsRefusedBeforeAnythingIsWritten) {
  Scene scene;
  scene.path = "slow";
  scene.particles.count = 50;
  scene.integration.dt = 0.0037;
  Phase first, slow;
  first.kind = slow.kind = PhaseKind::compress;
  first.to = 0.4;
  first.duration = 0.037;
  slow.to = 0.5;
  slow.strain_rate = 1e-300;
  slow.length_location = "slow.toml:30";
  scene.protocol = {first, slow};
  const mm::test::TempDir dir("mm_slow_phase");
  try {
    run_scene(scene, {dir.string(), false, false});
    FAIL() << "no error";
  } catch (const SceneError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("slow.toml:30: [[protocol]] #2 (compress): `strain_rate`"), std::string::npos) << m;
    EXPECT_NE(m.find("more than the 1e+15 steps"), std::string::npos) << m;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "observables.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "trajectory.h5"));
}
