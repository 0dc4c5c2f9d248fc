// A writer killed after flush() (never closed) leaves a file the reader opens, with every flushed
// frame intact: the engine can be interrupted without losing the trajectory.
#include "coarse/io/h5md_reader.hpp"
#include "coarse/io/h5md_writer.hpp"
#include "h5md_test_util.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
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

TEST(H5mdCrash, LiveFileOfAnotherProcessReadsItsFlushedFramesAndIsNotWrittenOver) {
  // The engine still running: its file is in SWMR mode, so the reader sees the frames of its
  // last flush (and, after a further flush, those too); a second writer may neither resume nor
  // overwrite it.
  test::ScratchDir dir;
  const std::string file = dir.file("live.h5");
  int ready[2], go[2];
  ASSERT_EQ(::pipe(ready), 0);
  ASSERT_EQ(::pipe(go), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    try {
      std::mt19937_64 rng(22);
      H5mdWriter w(file);
      char c = 1;
      for (int round = 0; round < 2; ++round) {
        for (int f = 0; f < 3; ++f) w.append(test::make_snapshot(20, 10 * round + f, rng, 5));
        w.flush();
        w.append(test::make_snapshot(20, 10 * round + 3, rng, 5));  // not flushed
        if (::write(ready[1], &c, 1) != 1) ::_exit(4);
        if (::read(go[0], &c, 1) != 1) ::_exit(5);  // keep the file open until the parent read
      }
      w.close();
      ::_exit(0);
    } catch (...) {
      ::_exit(3);
    }
  }
  char c = 0;
  for (int round = 0; round < 2; ++round) {
    ASSERT_EQ(::read(ready[0], &c, 1), 1);
    H5mdReader r(file);
    ASSERT_EQ(r.frame_count(), std::size_t(round == 0 ? 3 : 7));
    EXPECT_EQ(r.read_frame(r.frame_count() - 1).step, 10 * round + 2);
    EXPECT_TRUE(is_h5md_file(file));
    for (bool overwrite : {false, true}) {
      std::string msg;
      try {
        if (overwrite) {
          H5mdWriterOptions o;
          o.overwrite = true;
          H5mdWriter w(file, o);
        } else {
          H5mdWriter::resume(file, 1000);
        }
      } catch (const std::runtime_error& e) {
        msg = e.what();
      }
      EXPECT_NE(msg.find(file + ": is open for writing by another process"), std::string::npos)
          << msg;
    }
    c = 1;
    ASSERT_EQ(::write(go[1], &c, 1), 1);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  for (int fd : {ready[0], ready[1], go[0], go[1]}) ::close(fd);
  // Closed: every frame, the unflushed last one too.
  EXPECT_EQ(H5mdReader(file).frame_count(), 8u);
}

// Frame f of the random-kill test: one base frame, marked with f so that every frame differs.
// With a late layout the first kLateContacts frames have an empty contact list (the optional
// columns are created by a later frame, after flushes) and the observables begin at frame
// kLateObservables (so /observables is created after a flush too).
constexpr int kLateContacts = 5, kLateObservables = 4;
Snapshot kill_frame(const Snapshot& base, int f, bool late_layout) {
  Snapshot s = base;
  s.step = f;
  s.time = 0.1 * f;
  for (std::size_t i = 0; i < s.particles.size(); i += 97) s.particles.position[i].x() += f;
  if (late_layout && f < kLateContacts) {
    s.contacts = Contacts{};
    return s;
  }
  for (std::size_t k = 0; k < s.contacts->size(); k += 89) s.contacts->force[k].y() -= f;
  return s;
}
int first_observable_frame(bool late_layout) { return late_layout ? kLateObservables : 0; }

// Child of the random-kill test: appends frames (observables with each), flushing every 3, and
// reports the start (-n) and the end (+n) of each flush of n frames through the pipe.
[[noreturn]] void append_until_killed(const std::string& file, const Snapshot& base,
                                      bool late_layout, int report) {
  try {
    H5mdWriter w(file);
    for (int f = 0; f < 100000; ++f) {
      w.append(kill_frame(base, f, late_layout));
      if (f >= first_observable_frame(late_layout))
        w.append_observables(f, 0.1 * f, {{"energy", double(f)}, {"pressure", -double(f)}});
      if (f % 3 == 2) {
        const std::int32_t starting = -(f + 1), done = f + 1;
        if (::write(report, &starting, sizeof starting) != sizeof starting) ::_exit(4);
        w.flush();
        if (::write(report, &done, sizeof done) != sizeof done) ::_exit(4);
      }
    }
  } catch (...) {
    ::_exit(3);
  }
  ::_exit(0);
}

TEST(H5mdCrash, SigkillAtAnyMomentKeepsEveryFlushedFrame) {
  // The engine killed at any moment, inside a flush too: every frame of the last completed flush
  // must read back bit-exact, and no frame after the flush under way may be counted. A quarter
  // of the rounds kill after a random delay (most land between flushes); the others wait for the
  // start of a flush and kill within about one flush's duration (most land inside it: the rounds
  // that check what a kill inside H5Fflush leaves). Half of the rounds create the contact columns
  // and the observables after the first flushes (late layout). The writer before SWMR writing
  // failed this in 3 runs of 5 (4 files lost in 113 kills inside a flush, "addr overflow").
  test::ScratchDir dir;
  std::mt19937_64 rng(24), delays(23);
  const Snapshot base = test::make_snapshot(2000, 0, rng, 3000, test::ContactColumns::all());
  const int rounds = 40;
  int inside_flush = 0, between = 0;
  double flush_us = 2000;  // a running estimate of one flush's duration, from the child's reports
  for (int round = 0; round < rounds; ++round) {
    const bool late = round % 2 == 1, aim_at_flush = round % 4 != 0;
    const std::string file = dir.file("random_kill.h5");
    std::filesystem::remove(file);
    int report[2];
    ASSERT_EQ(::pipe(report), 0);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(report[0]);
      append_until_killed(file, base, late, report[1]);
    }
    ::close(report[1]);
    std::int32_t got = 0, last = 0, flushed = 0;
    auto next = [&] {
      EXPECT_EQ(::read(report[0], &got, sizeof got), ssize_t(sizeof got)) << "round " << round;
      last = got;
      if (got > 0) flushed = got;
    };
    // Until the first flush is done; then, aiming at a flush, until the start of one of flushes
    // 2..49 (HDF5 adds chunk-index nodes only every few dozen chunks), measuring the flushes on
    // the way.
    auto t_start = std::chrono::steady_clock::now();
    do {
      next();
    } while (got < 0);
    const int aim = 2 + int(delays() % 48);
    while (aim_at_flush && -got != 3 * aim) {
      next();
      const auto now = std::chrono::steady_clock::now();
      if (got < 0) t_start = now;
      else flush_us = 0.8 * flush_us + 0.2 * std::chrono::duration<double, std::micro>(now - t_start).count();
    }
    ::usleep(aim_at_flush ? useconds_t(double(delays() % 1000) / 1000.0 * 1.2 * flush_us)
                          : useconds_t(10000 + delays() % 300000));
    ::kill(pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    while (::read(report[0], &got, sizeof got) == ssize_t(sizeof got)) {
      last = got;
      if (got > 0) flushed = got;
    }
    ::close(report[0]);
    ASSERT_TRUE(WIFSIGNALED(status)) << "child ended before the kill: " << status;
    const bool inside = last < 0;
    inside_flush += inside;
    between += !inside;
    // Frames the file may count: those of the last completed flush, or (killed inside a flush)
    // those of the flush under way.
    const std::size_t at_least = std::size_t(flushed), at_most = std::size_t(inside ? -last : flushed);
    SCOPED_TRACE("round " + std::to_string(round) + (inside ? ", killed inside the flush of " +
                                                                   std::to_string(-last) + " frames"
                                                            : ", killed between flushes") +
                 ", " + std::to_string(flushed) + " frames flushed" + (late ? ", late layout" : ""));
    std::unique_ptr<H5mdReader> r;
    try {
      r = std::make_unique<H5mdReader>(file);
    } catch (const std::exception& e) {
      ADD_FAILURE() << e.what();
      continue;
    }
    const std::size_t frames = r->frame_count();
    EXPECT_GE(frames, at_least);
    EXPECT_LE(frames, at_most) << "a frame after the last flush was counted";
    try {
      for (std::size_t f = 0; f < frames; ++f) {
        const Snapshot expected = kill_frame(base, int(f), late);
        const Snapshot s = r->read_frame(f);
        ASSERT_EQ(s.step, expected.step);
        ASSERT_TRUE(test::same_bits(s.particles.position, expected.particles.position)) << f;
        ASSERT_TRUE(s.contacts);
        ASSERT_EQ(s.contacts->size(), expected.contacts->size()) << f;
        ASSERT_TRUE(test::same_bits(s.contacts->force, expected.contacts->force)) << f;
        ASSERT_TRUE(test::same_bits(s.contacts->delta_max, expected.contacts->delta_max)) << f;
      }
      // Observable rows: at least those of the last completed flush, each exact.
      const int first = first_observable_frame(late);
      const std::size_t rows_at_least = std::size_t(std::max(0, int(at_least) - first));
      const std::size_t rows_at_most = std::size_t(std::max(0, int(at_most) - first));
      const auto names = r->observable_names();
      if (rows_at_least > 0) {
        ASSERT_EQ(names.size(), 2u);
      }
      for (const auto& name : names) {
        const auto series = r->read_observable(name);
        EXPECT_GE(series.value.size(), rows_at_least) << name;
        EXPECT_LE(series.value.size(), rows_at_most) << name;
        const double sign = name == "energy" ? 1.0 : -1.0;
        for (std::size_t k = 0; k < series.value.size(); ++k) {
          ASSERT_EQ(series.step[k], std::int64_t(k) + first) << name;
          ASSERT_EQ(series.value[k], sign * double(std::int64_t(k) + first)) << name;
        }
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << e.what();
    }
  }
  // The test must have seen both kinds of kill to mean anything.
  EXPECT_GE(inside_flush, rounds / 8) << "too few kills landed inside a flush";
  EXPECT_GE(between, rounds / 8) << "too few kills landed between flushes";
  RecordProperty("kills_inside_flush", inside_flush);
  RecordProperty("kills_between_flushes", between);
  std::printf("[ kills ] %d inside a flush, %d between flushes\n", inside_flush, between);
}

TEST(H5mdCrash, RowsBeyondTheLastFlushMarkAreIgnored) {
  // What HDF5 may leave after a kill between flushes: datasets already extended past the flushed
  // state. The marks written at flush bound what the reader trusts.
  test::ScratchDir dir;
  const std::string file = dir.file("marks.h5");
  {
    std::mt19937_64 rng(25);
    H5mdWriter w(file);
    for (int f = 0; f < 5; ++f) {
      w.append(test::make_snapshot(10, f, rng, 4));
      w.append_observables(f, 0.1 * f, {{"energy", double(f)}});
    }
  }
  auto set_mark = [&](const char* object, const char* name, std::int64_t value) {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t o = H5Oopen(f, object, H5P_DEFAULT);
    const hid_t a = H5Aopen(o, name, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT64, &value);
    H5Aclose(a);
    H5Oclose(o);
    H5Fclose(f);
  };
  EXPECT_EQ(H5mdReader(file).frame_count(), 5u);  // close() marked all frames
  set_mark("/particles/all", "complete_frames", 2);
  set_mark("/observables/energy", "complete_rows", 3);
  H5mdReader r(file);
  EXPECT_EQ(r.frame_count(), 2u);
  EXPECT_EQ(r.steps().size(), 2u);
  EXPECT_THROW(r.read_frame(2), std::runtime_error);
  EXPECT_EQ(r.read_observable("energy").value, (std::vector<double>{0, 1, 2}));
}

}  // namespace
}  // namespace mm::coarse
