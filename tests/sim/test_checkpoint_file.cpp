// The checkpoint container: fields streamed to the file read back exactly (small ones gathered
// in the buffer, large ones written straight), and a write that is not committed leaves the
// previous checkpoint as it was and no temporary behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numeric>

#include "sim/engine/checkpoint_file.hpp"
#include "../common/temp_path.hpp"

using mm::sim::CheckpointReader;
using mm::sim::CheckpointWriter;

TEST(CheckpointFile, SmallAndLargeFieldsReadBackExactly) {
  const mm::test::TempDir dir("mm_ckfile");
  const auto file = dir / "checkpoint.mmck";
  std::vector<double> large(400000);  // 3.2 MB: more than the writer's buffer
  std::iota(large.begin(), large.end(), 0.25);
  const std::vector<std::uint32_t> small = {7, 8, 9};
  {
    CheckpointWriter w(file);
    w.put("a.scalar", std::int64_t{-42});
    w.put("b.small", small);
    w.put("c.large", large);
    w.put("d.empty", std::vector<double>{});
    w.put("e.after", 3.5);
    w.commit();
    EXPECT_EQ(w.payload_bytes() + 32, std::filesystem::file_size(file));
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "checkpoint.tmp"));
  const CheckpointReader r(file);
  EXPECT_EQ(r.scalar<std::int64_t>("a.scalar"), -42);
  EXPECT_EQ(r.array<std::uint32_t>("b.small"), small);
  EXPECT_EQ(r.array<double>("c.large"), large);
  EXPECT_TRUE(r.array<double>("d.empty").empty());
  EXPECT_EQ(r.scalar<double>("e.after"), 3.5);
}

TEST(CheckpointFile, AnUncommittedWriteKeepsThePreviousCheckpoint) {
  const mm::test::TempDir dir("mm_ckfile_keep");
  const auto file = dir / "checkpoint.mmck";
  {
    CheckpointWriter w(file);
    w.put("step", std::int64_t{100});
    w.commit();
  }
  {
    CheckpointWriter w(file);  // e.g. an exception while the state is written
    w.put("step", std::int64_t{200});
    w.put("big", std::vector<double>(300000, 1.0));
    EXPECT_TRUE(std::filesystem::exists(dir / "checkpoint.tmp"));
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "checkpoint.tmp"));
  EXPECT_EQ(CheckpointReader(file).scalar<std::int64_t>("step"), 100);
}

// A damaged header says so: a flip in its size field (bytes 12-15) used to be reported as
// "checkpoint format version 1; this micromacro reads version 1".
TEST(CheckpointFile, ADamagedHeaderSizeIsCorruptionNotAnotherVersion) {
  const mm::test::TempDir dir("mm_ckheader");
  const auto file = dir / "checkpoint.mmck";
  {
    CheckpointWriter w(file);
    w.put("a.scalar", std::int64_t{5});
    w.commit();
  }
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(12);
    f.put(static_cast<char>(0x7f));
  }
  try {
    const CheckpointReader r(file);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file.string()), std::string::npos) << what;
    EXPECT_NE(what.find("corrupt checkpoint header"), std::string::npos) << what;
    EXPECT_EQ(what.find("reads version"), std::string::npos) << what;
  }
}
