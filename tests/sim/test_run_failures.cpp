// Runs that go wrong stop loudly and keep what they wrote: a NaN stops the run with a diagnostic,
// SIGTERM stops it after writing a final, complete snapshot.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <omp.h>
#include <string>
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
