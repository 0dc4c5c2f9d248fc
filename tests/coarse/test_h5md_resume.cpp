// A run resumed from a checkpoint continues its trajectory: the file is cut back to the checkpoint
// step and extended, and ends up holding exactly what an uninterrupted run writes.
#include "coarse/io/h5md_reader.hpp"
#include "coarse/io/h5md_writer.hpp"
#include "h5md_test_util.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <sys/wait.h>
#include <unistd.h>

namespace mm::coarse {
namespace {

// Frame k of a deterministic run: step 10 k, contacts every frame but the first.
Snapshot run_frame(int k) {
  std::mt19937_64 rng(1000 + std::uint64_t(k));
  test::ContactColumns cols;
  cols.branch = cols.delta_max = true;
  Snapshot s = test::make_snapshot(40, 10 * k, rng, k == 0 ? 0 : 5 + std::size_t(k), cols, true);
  return s;
}

void write_observables(H5mdWriter& w, int k) {
  for (int sub = 0; sub < 2; ++sub) {  // two rows per frame: steps 10k and 10k + 5
    const std::int64_t step = 10 * k + 5 * sub;
    w.append_observables(step, 0.1 * double(step), {{"energy", double(step) * 0.5}});
  }
}

// Everything the reader returns, as comparable text of exact bit patterns.
std::string fingerprint(const std::string& file) {
  H5mdReader r(file);
  std::string out;
  auto bits = [&](double v) {
    std::uint64_t u;
    std::memcpy(&u, &v, 8);
    out += std::to_string(u) + ",";
  };
  for (std::size_t f = 0; f < r.frame_count(); ++f) {
    const Snapshot s = r.read_frame(f);
    out += "frame " + std::to_string(s.step) + ":";
    bits(s.time);
    for (const auto& p : s.particles.position) bits(p.x()), bits(p.y()), bits(p.z());
    for (const auto& v : s.particles.velocity) bits(v.x());
    if (s.contacts) {
      out += " contacts " + std::to_string(s.contacts->size()) + ":";
      for (auto id : s.contacts->id_j) out += std::to_string(id) + ",";
      for (const auto& b : s.contacts->branch) bits(b.z());
      for (double d : s.contacts->delta_max) bits(d);
    }
    out += "\n";
  }
  for (const auto& name : r.observable_names()) {
    const auto series = r.read_observable(name);
    out += name + ":";
    for (std::size_t k = 0; k < series.value.size(); ++k) {
      out += std::to_string(series.step[k]) + "=";
      bits(series.value[k]);
    }
  }
  return out;
}

TEST(H5mdResume, CutBackToTheCheckpointAndContinue) {
  test::ScratchDir dir;
  const std::string file = dir.file("resumed.h5"), straight = dir.file("straight.h5");
  {
    H5mdWriter w(straight);
    for (int k = 0; k < 8; ++k) {
      w.append(run_frame(k));
      write_observables(w, k);
    }
  }
  {
    H5mdWriter w(file);
    for (int k = 0; k < 6; ++k) {  // the run got to step 50, its checkpoint was at step 30
      w.append(run_frame(k));
      write_observables(w, k);
    }
  }
  {
    // The checkpoint at the end of frame 3: its observables go to step 35.
    H5mdWriter w = H5mdWriter::resume(file, 35);
    EXPECT_EQ(w.frames_written(), 4u);  // steps 0, 10, 20, 30
    for (int k = 4; k < 8; ++k) {
      w.append(run_frame(k));
      write_observables(w, k);
    }
  }
  H5mdReader r(file);
  ASSERT_EQ(r.frame_count(), 8u);
  EXPECT_EQ(r.read_observable("energy").step.size(), 16u);
  EXPECT_EQ(fingerprint(file), fingerprint(straight));
}

TEST(H5mdResume, KilledRunResumedFromItsCheckpointEqualsAnUninterruptedRun) {
  // The engine flushes at each checkpoint (every 3 frames); it is killed after frame 7, half way to
  // the next checkpoint. It resumes from the checkpoint at frame 5 (step 50) and runs to frame 9.
  test::ScratchDir dir;
  const std::string file = dir.file("killed.h5"), straight = dir.file("straight.h5");
  {
    H5mdWriter w(straight);
    for (int k = 0; k < 10; ++k) {
      w.append(run_frame(k));
      write_observables(w, k);
    }
  }
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    try {
      H5mdWriter w(file);
      for (int k = 0; k < 8; ++k) {
        w.append(run_frame(k));
        write_observables(w, k);
        if (k % 3 == 2) w.flush();  // checkpoints at frames 2 and 5
      }
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(9);  // no close: frames 6, 7 were never flushed
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 9) << status;
  {
    // Observable rows of step 50 and 55 belong to frame 5, written before the checkpoint flush:
    // the checkpoint is at the end of frame 5, so keep steps <= 55.
    H5mdWriter w = H5mdWriter::resume(file, 55);
    EXPECT_EQ(w.frames_written(), 6u);
    for (int k = 6; k < 10; ++k) {
      w.append(run_frame(k));
      write_observables(w, k);
    }
  }
  EXPECT_EQ(fingerprint(file), fingerprint(straight));
}

TEST(H5mdResume, ResumedFileKeepsItsParticleSetAndColumns) {
  test::ScratchDir dir;
  const std::string file = dir.file("fixed.h5");
  {
    H5mdWriter w(file);
    for (int k = 0; k < 3; ++k) w.append(run_frame(k));
  }
  H5mdWriter w = H5mdWriter::resume(file, 10);
  Snapshot other = run_frame(2);
  other.particles.id[0] = -1;
  EXPECT_THROW(w.append(other), std::runtime_error);
  Snapshot fewer_columns = run_frame(2);
  fewer_columns.contacts->branch.clear();
  EXPECT_THROW(w.append(fewer_columns), std::runtime_error);
  w.append(run_frame(2));
  w.close();
  EXPECT_EQ(H5mdReader(file).frame_count(), 3u);
}

TEST(H5mdResume, BeforeTheFirstFrameStartsOverWithTheSameLayout) {
  test::ScratchDir dir;
  const std::string file = dir.file("restart.h5");
  {
    H5mdWriter w(file);
    for (int k = 0; k < 3; ++k) {
      w.append(run_frame(k));
      write_observables(w, k);
    }
  }
  {
    H5mdWriter w = H5mdWriter::resume(file, -1);
    EXPECT_EQ(w.frames_written(), 0u);
    H5mdReader r(file);  // the cut-back state is flushed at once
    EXPECT_EQ(r.frame_count(), 0u);
    EXPECT_EQ(r.read_observable("energy").value.size(), 0u);
  }
  {
    H5mdWriter w = H5mdWriter::resume(file, -1);
    for (int k = 0; k < 2; ++k) {
      w.append(run_frame(k));
      write_observables(w, k);
    }
  }
  H5mdReader r(file);
  ASSERT_EQ(r.frame_count(), 2u);
  EXPECT_EQ(r.read_frame(1).contacts->size(), 6u);
  EXPECT_EQ(r.read_observable("energy").step, (std::vector<std::int64_t>{0, 5, 10, 15}));
}

TEST(H5mdResume, RefusesFilesItCannotContinue) {
  test::ScratchDir dir;
  auto message = [](const std::string& path) {
    try {
      H5mdWriter::resume(path, 0);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message(dir.file("none.h5")), dir.file("none.h5") + ": no such file (nothing to resume)");
  const std::string text = dir.file("text.h5");
  std::ofstream(text) << "not hdf5";
  EXPECT_EQ(message(text), text + ": not a readable HDF5 file");
}

}  // namespace
}  // namespace mm::coarse
