// Power cells against voro++'s radical tessellation (`voro++ -p -r`), the independent referee.
// voro++ 0.4.6 prints volumes with 6 significant digits (%g), which bounds the check at 1e-5.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "coarse/voronoi/power_cells.hpp"
#include "coarse/voronoi/sphere_text_reader.hpp"
#include "voronoi_packings.hpp"

namespace mm::coarse {
namespace {

bool have_voropp() { return std::system("command -v voro++ > /dev/null 2>&1") == 0; }

struct VoroCell {
  double volume;
  int faces;
};

// Runs voro++ on the snapshot (positions written with 17 digits) and reads `%i %v %s`.
std::map<std::int64_t, VoroCell> run_voropp(const Snapshot& s, const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / fmt::format("mm_voropp_{}_{}", name, ::getpid());
  std::filesystem::create_directories(dir);
  const auto input = dir / "spheres.txt";
  {
    std::ofstream f(input);
    for (std::size_t i = 0; i < s.particles.size(); ++i) {
      const Vec3 x = s.particles.position[i];
      f << fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g}\n", i, x.x(), x.y(), x.z(), s.particles.radius[i]);
    }
  }
  const Box& b = s.box;
  const std::string cmd = fmt::format("voro++ -p -r -c '%i %v %s' {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} '{}'",
                                      b.lo.x(), b.hi.x(), b.lo.y(), b.hi.y(), b.lo.z(), b.hi.z(), input.string());
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::map<std::int64_t, VoroCell> cells;
  std::ifstream out(input.string() + ".vol");
  std::int64_t id;
  VoroCell c;
  while (out >> id >> c.volume >> c.faces) cells[id] = c;
  std::filesystem::remove_all(dir);
  return cells;
}

void expect_agreement(const Snapshot& s, const PowerCells& mine, const std::map<std::int64_t, VoroCell>& voro) {
  std::size_t face_mismatch = 0;
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    const auto it = voro.find(static_cast<std::int64_t>(i));
    if (it == voro.end()) {  // voro++ writes nothing for an empty cell
      EXPECT_EQ(mine.cell_volume[i], 0.0) << i;
      continue;
    }
    EXPECT_NEAR(mine.cell_volume[i], it->second.volume, 1e-5 * it->second.volume) << mine.method << " " << i;
    if (mine.neighbour_count[i] != it->second.faces) ++face_mismatch;
  }
  EXPECT_EQ(voro.size() + mine.hidden, s.particles.size());
  EXPECT_EQ(face_mismatch, 0u) << mine.method;
}

TEST(PowerCellsVoroPP, DenseLammpsPackingAgreesWithVoroPP) {
  if (!have_voropp()) GTEST_SKIP() << "voro++ is not on PATH (apt-get install voro++): comparison skipped";
  const Snapshot s = read_sphere_text(MM_TEST_DATA "/voronoi/dense300.txt");
  const auto voro = run_voropp(s, "dense");
  ASSERT_EQ(voro.size(), s.particles.size());
  for (auto method : {PowerCellMethod::periodic, PowerCellMethod::images})
    expect_agreement(s, compute_power_cells(s, method), voro);
}

TEST(PowerCellsVoroPP, OverlappingRandomSpheresAgreeWithVoroPP) {
  if (!have_voropp()) GTEST_SKIP() << "voro++ is not on PATH (apt-get install voro++): comparison skipped";
  const Snapshot s = testing::random_packing(400, 0.5, 21);  // heavy overlaps, some hidden cells
  const auto voro = run_voropp(s, "random");
  const PowerCells mine = compute_power_cells(s);
  EXPECT_GT(mine.hidden, 0u) << "the case is meant to contain hidden particles";
  expect_agreement(s, mine, voro);
}

}  // namespace
}  // namespace mm::coarse
