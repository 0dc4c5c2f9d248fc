// A writer killed after flush() (never closed) leaves a file the reader opens, with every flushed
// frame intact: the engine can be interrupted without losing the trajectory.
#include "coarse/io/h5md_reader.hpp"
#include "coarse/io/h5md_writer.hpp"
#include "h5md_test_util.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

namespace mm::coarse {
namespace {

// Child: writes `frames` frames and observables, flushes, then dies without closing.
void write_and_die(const std::string& file, int frames, bool sigkill) {
  try {
    std::mt19937_64 rng(21);
    H5mdWriter w(file);
    for (int f = 0; f < frames; ++f) {
      w.append(test::make_snapshot(200, 10 * f, rng, 50 + f, test::ContactColumns::all(), true));
      w.append_observables(10 * f, 0.1 * f, {{"energy", double(f)}});
    }
    w.flush();
    if (sigkill) ::kill(::getpid(), SIGKILL);
    ::_exit(9);
  } catch (...) {
    ::_exit(3);
  }
}

void check_flushed_frames(bool sigkill) {
  test::ScratchDir dir;
  const std::string file = dir.file("killed.h5");
  const int frames = 6;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) write_and_die(file, frames, sigkill);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  if (sigkill) {
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;
  } else {
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 9) << status;
  }

  // The same frames, regenerated from the same seed.
  std::mt19937_64 rng(21);
  H5mdReader r(file);
  ASSERT_EQ(r.frame_count(), std::size_t(frames));
  for (int f = 0; f < frames; ++f) {
    const Snapshot expected =
        test::make_snapshot(200, 10 * f, rng, 50 + f, test::ContactColumns::all(), true);
    const Snapshot s = r.read_frame(std::size_t(f));
    EXPECT_EQ(s.step, expected.step);
    EXPECT_TRUE(test::same_bits(s.particles.position, expected.particles.position)) << f;
    ASSERT_TRUE(s.contacts);
    EXPECT_EQ(s.contacts->id_j, expected.contacts->id_j) << f;
    EXPECT_TRUE(test::same_bits(s.contacts->delta_max, expected.contacts->delta_max)) << f;
  }
  const auto energy = r.read_observable("energy");
  ASSERT_EQ(energy.value.size(), std::size_t(frames));
  EXPECT_EQ(energy.value.back(), double(frames - 1));
}

TEST(H5mdCrash, ExitWithoutCloseKeepsFlushedFrames) { check_flushed_frames(false); }
TEST(H5mdCrash, SigkillWithoutCloseKeepsFlushedFrames) { check_flushed_frames(true); }

TEST(H5mdCrash, LiveFileOfAnotherProcessIsReportedAsLocked) {
  // The engine still running: HDF5 locks its file. The reader must say so, not call it corrupt.
  // (HDF5_USE_FILE_LOCKING=FALSE, read once when HDF5 starts, lifts the lock: checked by hand.)
  test::ScratchDir dir;
  const std::string file = dir.file("live.h5");
  int ready[2], done[2];
  ASSERT_EQ(::pipe(ready), 0);
  ASSERT_EQ(::pipe(done), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    try {
      std::mt19937_64 rng(22);
      H5mdWriter w(file);
      for (int f = 0; f < 2; ++f) w.append(test::make_snapshot(20, f, rng, 5));
      w.flush();
      char c = 1;
      if (::write(ready[1], &c, 1) != 1) ::_exit(4);
      if (::read(done[0], &c, 1) != 1) ::_exit(5);  // keep the file open until the parent read
      ::_exit(0);
    } catch (...) {
      ::_exit(3);
    }
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  std::string msg;
  try {
    H5mdReader r(file);
  } catch (const std::runtime_error& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find(file + ": is open for writing by another process"), std::string::npos) << msg;
  c = 1;
  ASSERT_EQ(::write(done[1], &c, 1), 1);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  for (int fd : {ready[0], ready[1], done[0], done[1]}) ::close(fd);
}

}  // namespace
}  // namespace mm::coarse
