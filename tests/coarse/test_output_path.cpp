// The --out check every subcommand makes before writing (coarse/io/output_path.hpp): an --out
// that is one of the command's inputs, or an existing directory, is refused with a message naming
// the paths, the input is left as it was and no OUT.tmp is left behind.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "../common/temp_path.hpp"
#include "coarse/fields/fields_h5.hpp"
#include "coarse/io/convert.hpp"
#include "coarse/io/output_path.hpp"

namespace mm::coarse {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::string data(const std::string& rel) { return std::string(MM_TEST_DATA) + "/" + rel; }

TEST(OutputPath, SameFileSeesThroughSpellingsAndLinks) {
  const mm::test::TempDir dir("mm_output_path");
  const fs::path a = dir / "a.csv", b = dir / "b.csv", link = dir / "hard.csv";
  write(a, "x\n");
  write(b, "x\n");
  fs::create_hard_link(a, link);
  EXPECT_TRUE(io::same_file(a.string(), (dir / "." / "a.csv").string()));
  EXPECT_TRUE(io::same_file(a.string(), link.string()));  // equivalent: one inode
  EXPECT_FALSE(io::same_file(a.string(), b.string()));    // same content, other file
  // Neither exists: the weakly canonical paths decide.
  EXPECT_TRUE(io::same_file((dir / "new.h5").string(), (dir / "sub" / ".." / "new.h5").string()));
  EXPECT_FALSE(io::same_file((dir / "new.h5").string(), (dir / "other.h5").string()));
}

TEST(OutputPath, RefusesAnInputOrADirectoryNamingThem) {
  const mm::test::TempDir dir("mm_output_path_check");
  const fs::path in = dir / "in.csv";
  write(in, "x\n");
  try {
    io::check_output_path({"--out", (dir / "./in.csv").string()}, {{"--contacts", ""}, {"input", in.string()}});
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("is the same file as the input " + in.string()), std::string::npos)
        << e.what();
  }
  try {
    io::check_output_path({"--out", dir.string()}, {{"input", in.string()}});
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), fmt::format("--out {} is a directory: give the file to write", dir.string()));
  }
  EXPECT_NO_THROW(io::check_output_path({"--out", (dir / "out.csv").string()}, {{"input", in.string()}}));
  EXPECT_NO_THROW(io::check_output_path({"--out", ""}, {{"input", in.string()}}));  // no --out
}

// The library refuses it too, before writing: its .xdmf would be written over the fields.
TEST(OutputPath, FieldsFileThatIsItsOwnXdmfIsRefused) {
  const mm::test::TempDir dir("mm_output_path_xdmf");
  EXPECT_EQ(fields_xdmf_path((dir / "f.h5").string()), (dir / "f.xdmf").string());
  EXPECT_THROW(write_fields_h5((dir / "f.xdmf").string(), CgFields{}, FieldsMetadata{}), std::invalid_argument);
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

// Each subcommand on copies of real inputs, with --out naming one of them or a directory.
class EveryCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::copy_file(data("lammps/atoms.dump"), dir / "atoms.dump");
    fs::copy_file(data("lammps/contacts.dump"), dir / "contacts.dump");
    fs::copy_file(data("voronoi/dense300.txt"), dir / "spheres.txt");
    fs::copy_file(data("jam/quick_observables.csv"), dir / "observables.csv");
    io::ReadOptions o;
    o.contacts = (dir / "contacts.dump").string();
    io::convert_to_h5md((dir / "atoms.dump").string(), (dir / "trajectory.h5").string(), o, false);
    write(dir / "scene.toml", "[contact]\n");
    write(dir / "curve.png", "[contact]\n");  // a scene named like contact-curve's plot
    write(dir / "overlaps.csv", "delta\n0\n1e-3\n");
    fs::copy_file(dir / "observables.csv", dir / "pressure.png");  // plot's input, named like its output
    fs::create_directory(dir / "folder");
    for (const auto& f : fs::directory_iterator(dir.path())) before[f.path().filename().string()] = slurp(f.path());
  }

  // Runs `micromacro ARGS` (paths relative to the folder); expects a refusal whose message has
  // `expected`, and every file of the folder as it was, none added (no .tmp, no .part).
  void expect_refused(const std::string& args, const std::string& expected) {
    SCOPED_TRACE(args);
    const fs::path log = dir.path().parent_path() / fmt::format("mm_output_path_log_{}", ::getpid());
    const int status = std::system(
        fmt::format("cd '{}' && '{}' {} > '{}' 2>&1", dir.string(), MM_BINARY, args, log.string()).c_str());
    const std::string output = slurp(log);
    fs::remove(log);
    EXPECT_NE(status, 0) << output;
    EXPECT_NE(output.find(expected), std::string::npos) << output;
    std::size_t files = 0;
    for (const auto& f : fs::directory_iterator(dir.path())) {
      const std::string name = f.path().filename().string();
      ++files;
      ASSERT_TRUE(before.count(name)) << "left behind: " << name;
      EXPECT_EQ(slurp(f.path()), before[name]) << name << " was changed";
    }
    EXPECT_EQ(files, before.size());
  }

  mm::test::TempDir dir{"mm_output_path_cli"};
  std::map<std::string, std::string> before;
};

TEST_F(EveryCommand, RefusesAnOutThatIsOneOfItsInputs) {
  const std::string same = "is the same file as the";
  expect_refused("cg trajectory.h5 --out ./trajectory.h5", same + " input trajectory.h5");
  expect_refused("cg atoms.dump --contacts contacts.dump --out contacts.dump", same + " --contacts contacts.dump");
  expect_refused("curves trajectory.h5 --out trajectory.h5 --overwrite", same + " input trajectory.h5");
  expect_refused("jam observables.csv --out observables.csv", same + " input observables.csv");
  expect_refused("voronoi spheres.txt --out spheres.txt", same + " input spheres.txt");
  expect_refused("convert trajectory.h5 --out trajectory.h5 --overwrite", same + " input trajectory.h5");
  expect_refused("convert atoms.dump --contacts contacts.dump --out contacts.dump --overwrite",
                 same + " --contacts contacts.dump");
  expect_refused("contact-curve --scene scene.toml --radii 1,1 --overlaps overlaps.csv --out overlaps.csv --no-plot",
                 same + " --overlaps overlaps.csv");
  expect_refused("contact-curve --scene curve.png --radii 1,1 --overlaps overlaps.csv --out curve.csv",
                 "the plot of --out curve.png " + same + " --scene curve.png");
  expect_refused("plot pressure.png --out ./", same + " observables pressure.png");
}

// An input pattern stands for the files it matches, a MercuryDPM file for its stem's others, and
// cg's .xdmf is an output too. All were compared as written: `cg 'dump.*.txt' --out dump.14500.txt` replaced that frame by the fields,
// and `--out f.xdmf` wrote the fields, then the .xdmf over them.
TEST_F(EveryCommand, RefusesAPatternsFileAndCgsXdmf) {
  for (const char* frame : {"dump.14500.txt", "dump.15000.txt"}) {
    fs::copy_file(data(std::string("lammps/frames/") + frame), dir / frame);
    before[frame] = slurp(dir / frame);
  }
  fs::copy_file(dir / "atoms.dump", dir / "atoms.xdmf");
  before["atoms.xdmf"] = slurp(dir / "atoms.xdmf");
  const std::string same = "is the same file as the";
  expect_refused("cg 'dump.*.txt' --out dump.14500.txt --radius 0.5 --density 1",
                 same + " input dump.*.txt (its file ./dump.14500.txt)");
  expect_refused("convert 'dump.*.txt' --out ./dump.15000.txt --radius 0.5 --density 1 --overwrite",
                 same + " input dump.*.txt (its file ./dump.15000.txt)");
  expect_refused("cg atoms.dump --contacts 'dump.*.txt' --out dump.15000.txt", same + " --contacts dump.*.txt");
  expect_refused("cg atoms.dump --out fields.xdmf", "--out fields.xdmf: the grid's fields go to an HDF5 file");
  // A MercuryDPM input stands for its stem's .data, .fstat and .restart, which the reader opens.
  for (const char* f : {"smoke.data.gz", "smoke.fstat.gz", "smoke.restart.gz"}) {
    fs::copy_file(data(std::string("mercurydpm/") + f), dir / f);
    before[f] = slurp(dir / f);
  }
  expect_refused("cg smoke.data.gz --frames 0 --out smoke.fstat.gz", same + " input smoke.data.gz (its file smoke.fstat.gz)");
  expect_refused("curves smoke.fstat.gz --out smoke.restart.gz --overwrite",
                 same + " input smoke.fstat.gz (its file smoke.restart.gz)");
  expect_refused("cg atoms.xdmf --format lammps --out atoms.h5", "the .xdmf of --out atoms.h5: atoms.xdmf " + same + " input atoms.xdmf");
}

TEST_F(EveryCommand, RefusesAnOutThatIsADirectory) {
  for (const char* command : {"cg trajectory.h5", "curves trajectory.h5 --overwrite", "jam observables.csv",
                              "voronoi spheres.txt", "convert trajectory.h5 --overwrite",
                              "contact-curve --scene scene.toml --radii 1,1 --overlaps overlaps.csv --no-plot"})
    expect_refused(fmt::format("{} --out folder", command), "--out folder is a directory");
}

}  // namespace
}  // namespace mm::coarse
