// `micromacro voronoi`: the real program on a real file, and its refusals.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../common/temp_path.hpp"
#include "coarse/io/h5md_writer.hpp"
#include "coarse/voronoi/power_cells.hpp"
#include "coarse/voronoi/sphere_text_reader.hpp"

namespace mm::coarse {
namespace {

// One folder for the whole test program, removed when it exits.
std::filesystem::path scratch(const std::string& name) {
  static const mm::test::TempDir dir("mm_voronoi_cli");
  return dir / name;
}

int run(const std::string& args, const std::filesystem::path& log) {
  return std::system(fmt::format("'{}' voronoi {} > '{}' 2>&1", MM_BINARY, args, log.string()).c_str());
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(VoronoiCommand, WritesOneRowPerParticleMatchingTheLibrary) {
  const std::string input = MM_TEST_DATA "/voronoi/dense300.txt";
  const auto out = scratch("cells.csv"), log = scratch("log.txt");
  ASSERT_EQ(run(fmt::format("'{}' --out '{}'", input, out.string()), log), 0) << slurp(log);
  EXPECT_NE(slurp(log).find("global volume fraction"), std::string::npos) << slurp(log);
  const Snapshot s = read_sphere_text(input);
  const PowerCells c = compute_power_cells(s);
  std::ifstream f(out);
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "id,radius,cell_volume,local_volume_fraction,local_volume_fraction_overlap_corrected,neighbours");
  std::size_t rows = 0;
  double volume = 0.0;
  while (std::getline(f, line)) {
    std::istringstream in(line);
    std::int64_t id;
    double r, v, nu, nuc;
    int nb;
    char comma;
    ASSERT_TRUE(in >> id >> comma >> r >> comma >> v >> comma >> nu >> comma >> nuc >> comma >> nb) << line;
    EXPECT_EQ(id, s.particles.id[rows]);
    EXPECT_EQ(v, c.cell_volume[rows]);
    EXPECT_EQ(nu, c.local_volume_fraction[rows]);
    EXPECT_EQ(nb, c.neighbour_count[rows]);
    volume += v;
    ++rows;
  }
  EXPECT_EQ(rows, s.particles.size());
  EXPECT_NEAR(volume / s.box.volume(), 1.0, 1e-12);
}

// Reads one frame of our H5MD trajectory (written by the real writer): frame 1 is frame 0 with
// every particle shifted, wrapped by the box, so only the per-particle values can tell them apart.
TEST(VoronoiCommand, ReadsTheRequestedFrameOfAnH5mdTrajectory) {
  Snapshot s = read_sphere_text(MM_TEST_DATA "/voronoi/dense300.txt");
  s.particles.mass.assign(s.particles.size(), 1.0);
  const auto h5 = scratch("trajectory.h5"), out = scratch("h5.csv"), log = scratch("h5.log");
  std::filesystem::remove(h5);
  Snapshot moved = s;
  moved.step = 100;
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    moved.particles.position[i] = s.box.lo + (s.particles.position[i] - s.box.lo + Vec3(0.3 * (i % 7), 0.0, 0.1)).cwiseMax(0.0);
  {
    H5mdWriter w(h5.string());
    w.append(s);
    w.append(moved);
    w.close();
  }
  ASSERT_EQ(run(fmt::format("'{}' --frame 1 --out '{}'", h5.string(), out.string()), log), 0) << slurp(log);
  const PowerCells c = compute_power_cells(moved);
  std::ifstream f(out);
  std::string line;
  std::getline(f, line);
  for (std::size_t i = 0; std::getline(f, line); ++i) {
    const std::string volume = line.substr(line.find(',', line.find(',') + 1) + 1);
    EXPECT_DOUBLE_EQ(std::stod(volume), c.cell_volume[i]) << line;
  }
  EXPECT_NE(run(fmt::format("'{}' --frame 2 --out '{}'", h5.string(), out.string()), log), 0);
  EXPECT_NE(slurp(log).find("frames 0..1"), std::string::npos) << slurp(log);
}

// The LAMMPS dump the fixture was converted from (tests/benchmarks/dump_to_spheres.sh), read by
// the dump readers: the same cells.
TEST(VoronoiCommand, ReadsTheLammpsDumpLikeItsSphereFile) {
  const auto a = scratch("from_txt.csv"), b = scratch("from_dump.csv"), log = scratch("dump.log");
  ASSERT_EQ(run(fmt::format("'{}' --out '{}'", MM_TEST_DATA "/voronoi/dense300.txt", a.string()), log), 0) << slurp(log);
  ASSERT_EQ(run(fmt::format("'{}' --out '{}'", MM_TEST_DATA "/voronoi/dense300.dump", b.string()), log), 0) << slurp(log);
  EXPECT_EQ(slurp(a), slurp(b));
  EXPECT_NE(run(fmt::format("'{}' --frame 1 --out '{}'", MM_TEST_DATA "/voronoi/dense300.dump", b.string()), log), 0);
  EXPECT_NE(slurp(log).find("fewer frames"), std::string::npos) << slurp(log);
}

TEST(VoronoiCommand, BadInputNamesFileAndLine) {
  const auto input = scratch("bad.txt"), out = scratch("bad.csv"), log = scratch("bad.log");
  std::ofstream(input) << "# box 0 10 0 10 0 10\n1 2 3 0.5\n4 5 six 0.5\n";
  EXPECT_NE(run(fmt::format("'{}' --out '{}'", input.string(), out.string()), log), 0);
  EXPECT_NE(slurp(log).find(input.string() + ":3:"), std::string::npos) << slurp(log);
  EXPECT_FALSE(std::filesystem::exists(out));
  std::ofstream(input) << "1 2 3 0.5\n";
  EXPECT_NE(run(fmt::format("'{}' --out '{}'", input.string(), out.string()), log), 0);
  EXPECT_NE(slurp(log).find(":1: expected `# box"), std::string::npos) << slurp(log);
  std::ofstream(input) << "# box 0 10 0 10 0 10\n1 2 3 0.5\n";
  EXPECT_NE(run(fmt::format("'{}' --out '{}' --frame 3", input.string(), out.string()), log), 0);
  EXPECT_NE(slurp(log).find("--frame 3"), std::string::npos) << slurp(log);
  EXPECT_NE(run(fmt::format("'{}' --out '{}' --method simplex", input.string(), out.string()), log), 0);
}

TEST(SphereTextReader, ReadsBothLayouts) {
  const auto input = scratch("four.txt");
  std::ofstream(input) << "# box -1 9 0 10 0 12\n# comment\n1 2 3 0.5\n\n4 5 6 0.25\r\n";
  const Snapshot s = read_sphere_text(input.string());
  ASSERT_EQ(s.particles.size(), 2u);
  EXPECT_EQ(s.particles.id[1], 1);
  EXPECT_EQ(s.box.lo.x(), -1.0);
  EXPECT_EQ(s.box.hi.z(), 12.0);
  EXPECT_EQ(s.particles.radius[1], 0.25);
  std::ofstream(input) << "# box 0 10 0 10 0 10\n17 1 2 3 0.5\n18 4 5 6 0.25 \n";
  const Snapshot t = read_sphere_text(input.string());
  EXPECT_EQ(t.particles.id[0], 17);
  EXPECT_EQ(t.particles.position[1].z(), 6.0);
  std::ofstream(input) << "# box 0 10 0 10 0 10\n17 1 2 3 0.5\n4 5 6 0.25\n";
  EXPECT_THROW(read_sphere_text(input.string()), std::runtime_error);
  std::ofstream(input) << "# box 0 10 0 10 0 10\n1 2 3 -0.5\n";
  EXPECT_THROW(read_sphere_text(input.string()), std::runtime_error);
  std::ofstream(input) << "# box 0 10 5 5 0 10\n1 2 3 0.5\n";
  EXPECT_THROW(read_sphere_text(input.string()), std::runtime_error);
}

}  // namespace
}  // namespace mm::coarse
