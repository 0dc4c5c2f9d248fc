// The shared benchmark scene against LAMMPS itself: the same init.data, the same physics
// (linear elastic, constant damping, linear tangential history, full-radius tangential arm),
// LAMMPS's pressure every 500 steps stored in tests/data/lammps-bench/lammps_first6000.log
// (made by bench_first6000.in beside it with Debian's lmp 20220623).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "csv_rows.hpp"
#include "sim/engine/scene_runner.hpp"
#include "sim/scene/scene.hpp"
#include "../common/temp_path.hpp"

using namespace mm::sim;

namespace {
// step -> {kinetic energy, pressure} from LAMMPS's thermo table
std::map<long, std::pair<double, double>> read_lammps_thermo(const std::string& path) {
  std::ifstream in(path);
  std::map<long, std::pair<double, double>> rows;
  std::string line;
  bool table = false;
  while (std::getline(in, line)) {
    if (line.rfind("Step", 0) == 0) { table = true; continue; }
    if (line.rfind("Loop time", 0) == 0) table = false;
    if (!table) continue;
    std::istringstream ls(line);
    long step, atoms;
    double ke, press, vol;
    if (ls >> step >> atoms >> ke >> press >> vol) rows[step] = {ke, press};
  }
  return rows;
}

std::map<long, std::pair<double, double>> read_ours(const std::string& path) {
  std::map<long, std::pair<double, double>> rows;
  for (const auto& row : mm::sim::test::read_csv_rows(path))
    rows[std::stol(row.at("step"))] = {std::stod(row.at("e_kin")), std::stod(row.at("p"))};
  return rows;
}
}  // namespace

TEST(LammpsCrossCheck, PressureHistoryOfTheBenchmarkSqueezeAgreesWithLammps) {
  const std::string data = std::string(MM_TEST_DATA) + "/lammps-bench";
  Scene scene = read_scene(std::string(MM_SOURCE_DIR) + "/data/scenes/lammps-bench.toml");
  scene.particles.from = data + "/init.data";
  scene.protocol.resize(1);
  scene.protocol[0].steps = 6000;
  scene.output.observables_every = 500;
  const mm::test::TempDir out("mm_lammps_crosscheck");
  run_scene(scene, {out.string(), false, false});
  const auto lammps = read_lammps_thermo(data + "/lammps_first6000.log");
  const auto ours = read_ours((out / "observables.csv").string());
  ASSERT_EQ(lammps.size(), 13u);
  int compared = 0;
  for (const auto& [step, ref] : lammps) {
    if (step == 0) continue;  // our first row is after the first step
    ASSERT_TRUE(ours.count(step)) << step;
    const auto [ke, p] = ours.at(step);
    // LAMMPS's kinetic pressure uses 3N - 3 degrees of freedom; the difference is 1/N of it.
    EXPECT_NEAR(p / ref.second - 1.0, 0.0, 2e-3) << "pressure at step " << step;
    // lj units normalise thermo `ke` per degree of freedom triple: ke = KE / (N - 1).
    EXPECT_NEAR(ke / (ref.first * 4999.0) - 1.0, 0.0, 2e-3) << "kinetic energy at step " << step;
    ++compared;
  }
  EXPECT_EQ(compared, 12);
}
