// The paper's curves from trajectories: from LAMMPS dumps (pressure equal to LAMMPS's own), and
// from our trajectory.h5, both from its observables series and from its frames, equal to the
// engine's observables.csv; `jam` on a trajectory.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "analysis/curves/macro_curves.hpp"
#include "analysis/jamming/jam_analysis.hpp"
#include "coarse/io/trajectory_reader.hpp"
#include "../common/temp_path.hpp"

namespace mm::analysis {
namespace {

std::string data(const std::string& name) { return std::string(MM_TEST_DATA) + "/" + name; }

std::vector<double> first_numbers(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') break;
  std::istringstream s(line);
  std::vector<double> v;
  for (double x; s >> x;) v.push_back(x);
  return v;
}

TEST(MacroCurves, LammpsDumpGivesLammpsPressureAndCounts) {
  MacroOptions o;
  o.read.contacts = data("lammps/granular_contacts.dump");
  o.k = 2.0e5;
  const CsvTable t = CsvTable::parse(macro_curve_csv(data("lammps/granular_atoms.dump"), o), "curves");
  ASSERT_EQ(t.rows(), 1u);
  const auto ref = first_numbers(data("lammps/granular_pressure.txt"));
  ASSERT_GE(ref.size(), 10u);
  const double p = (ref[1] + ref[2] + ref[3]) / 3.0, p_virial = (ref[7] + ref[8] + ref[9]) / 3.0;
  EXPECT_NEAR(t.numbers("p")[0], p, 1e-6 * std::abs(p));
  EXPECT_NEAR(t.numbers("p_contact")[0], p_virial, 1e-6 * std::abs(p));
  const double contacts = t.numbers("contacts")[0];
  EXPECT_GT(contacts, 0.0);
  EXPECT_GT(t.numbers("c")[0], 0.0);
  double fractions = 0.0;
  for (const char* f : {"f0", "f1", "f2", "f3", "f4", "f5", "f6plus"}) fractions += t.numbers(f)[0];
  EXPECT_NEAR(fractions, 1.0, 1e-12);
  EXPECT_LE(t.numbers("nonrattler_fraction")[0], t.numbers("n4_fraction")[0]);
  EXPECT_TRUE(std::isfinite(t.numbers("p_star")[0]));
}

// A frame without radii (a foreign H5MD file may leave them out) is refused: nu and P* came out
// 0 in every row, and `jam` then said only that no row was on the compression branch.
TEST(MacroCurves, AFrameWithoutRadiiIsRefusedNotGivenZeroVolumeFraction) {
  MacroOptions o;
  o.read.contacts = data("lammps/granular_contacts.dump");
  o.k = 2.0e5;
  auto source = coarse::io::open_trajectory(data("lammps/granular_atoms.dump"), o.read);
  coarse::Snapshot s;
  ASSERT_TRUE(source->next(s));
  EXPECT_NO_THROW(macro_row(s, o));
  s.particles.radius.clear();
  try {
    macro_row(s, o);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("radius"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(s.source), std::string::npos) << e.what();
  }
}

TEST(MacroCurves, JamOnAForeignTrajectoryWithoutStiffnessAsksForIt) {
  JamOptions o;
  o.input = data("lammps/granular_atoms.dump");
  o.curves.read.contacts = data("lammps/granular_contacts.dump");
  try {
    run_jam(o);
    FAIL() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("--k"), std::string::npos) << e.what();
  }
}

class OurTrajectory : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_.emplace("mm_macro_curves");  // one run for the suite, removed after its last test
    dir_ = folder_->path();
    const auto scene = dir_ / "scene.toml";
    std::ofstream(scene) << R"([particles]
count = 200
radius_min = 0.5
radius_max = 1.5
density = 2000.0
seed = 3
initial_volume_fraction = 0.5
[contact]
k = 1.5e5
k1_over_k = 0.666
kc_over_k = 1.0
phi_f = 0.05
gamma_n = 1000.0
kt_over_k = 0.2866
mu_s = 0.5
mu_d = 0.5
gammat_over_gamma = 0.2
gammab_over_gamma = 0.15
gammabr_over_gamma = 0.03
[integration]
dt = 0.0037
[[protocol]]
kind = "compress"
to = 0.68
duration = 40.0
[output]
observables_every = 200
snapshots_every = 2000
contacts = true
)";
    const std::string cmd = std::string(MM_BINARY) + " run " + scene.string() + " --out " +
                            (dir_ / "run").string() + " --quiet > /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  static void TearDownTestSuite() { folder_.reset(); }
  static inline std::optional<test::TempDir> folder_;
  static inline std::filesystem::path dir_;
};

TEST_F(OurTrajectory, ObservablesSeriesEqualObservablesCsv) {
  const CsvTable csv = CsvTable::read((dir_ / "run/observables.csv").string());
  const CsvTable h5 = load_curve_table((dir_ / "run/trajectory.h5").string(), MacroOptions{});
  ASSERT_EQ(h5.rows(), csv.rows());
  for (const char* col : {"step", "nu", "p_star", "c4_star", "c_rattler_free", "f4"})
    for (std::size_t r = 0; r < csv.rows(); ++r)
      EXPECT_NEAR(h5.numbers(col)[r], csv.numbers(col)[r], 1e-9 * (1 + std::abs(csv.numbers(col)[r])))
          << col << " row " << r;
}

TEST_F(OurTrajectory, FramesGiveTheObservablesOfTheirStep) {
  const CsvTable csv = CsvTable::read((dir_ / "run/observables.csv").string());
  MacroOptions o;
  o.use_observables = false;
  o.k = 1.5e5;
  const CsvTable frames = load_curve_table((dir_ / "run/trajectory.h5").string(), o);
  ASSERT_GE(frames.rows(), 3u);
  std::size_t matched = 0;
  for (std::size_t f = 0; f < frames.rows(); ++f)
    for (std::size_t r = 0; r < csv.rows(); ++r) {
      if (csv.numbers("step")[r] != frames.numbers("step")[f]) continue;
      ++matched;
      for (const char* col : {"nu", "p", "p_star", "contacts", "c4_star", "c_rattler_free",
                              "nonrattler_fraction", "f0", "f6plus"})
        EXPECT_NEAR(frames.numbers(col)[f], csv.numbers(col)[r],
                    1e-9 * (1 + std::abs(csv.numbers(col)[r])))
            << col << " step " << csv.numbers("step")[r];
    }
  EXPECT_EQ(matched, frames.rows());
}

TEST_F(OurTrajectory, JamReadsTheTrajectoryDirectly) {
  JamOptions o;
  o.input = (dir_ / "run/trajectory.h5").string();
  o.method = "onset";
  const JamReport r = run_jam(o);
  EXPECT_GT(r.rows, 10);
  EXPECT_EQ(r.split_method, "d(nu)");
}

}  // namespace
}  // namespace mm::analysis
