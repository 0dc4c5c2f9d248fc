// `micromacro cg --global` on a LAMMPS atom dump + its contact dump prints LAMMPS's own pressure
// tensor (thermo pxx..pyz, kinetic + virial) to 1e-6: the whole path, program included.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fmt/format.h>
#include <sstream>

#include "../common/temp_path.hpp"
#include "dump_fixtures.hpp"

namespace mm::coarse {
namespace {

TEST(CgGlobalVsLammps, ProgramPrintsLammpsPressureTensor) {
  const mm::test::TempDir dir("mm_cg_global_lammps");
  const std::string log = (dir / "out.txt").string();
  const std::string cmd = fmt::format(
      "{} cg {} --contacts {} --columns lammps-granular --global --frames 0 --out {} > {} 2>&1",
      MM_BINARY, test::data("lammps/atoms.dump"), test::data("lammps/contacts.dump"),
      (dir / "fields.h5").string(), log);
  ASSERT_EQ(std::system(cmd.c_str()), 0) << test::slurp(log);
  // the three matrix lines after "box average"
  std::istringstream in(test::slurp(log));
  std::string line;
  while (std::getline(in, line) && line.find("box average") == std::string::npos) {
  }
  Eigen::Matrix3d s;
  for (int r = 0; r < 3; ++r) {
    ASSERT_TRUE(std::getline(in, line));
    std::istringstream ls(line);
    ls >> s(r, 0) >> s(r, 1) >> s(r, 2);
  }
  const auto ref = test::read_table(test::data("lammps/pressure.txt"));
  const std::array<double, 6> ours = test::lammps_order(s);
  const double p = (ref[0][1] + ref[0][2] + ref[0][3]) / 3.0;
  for (int k = 0; k < 6; ++k)  // off-diagonals relative to the pressure; they are ~3 % of it
    EXPECT_NEAR(ours[k], ref[0][1 + k], 1e-6 * (k < 3 ? std::abs(ref[0][1 + k]) : p)) << "component " << k;
}

}  // namespace
}  // namespace mm::coarse
