// The jamming analysis on real output of our engine (tests/data/jam/quick_observables.csv), and
// the choice of the rows of a branch when a protocol has several phases of the same kind.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>

#include "analysis/jamming/jam_analysis.hpp"
#include "../common/temp_path.hpp"

namespace mm::analysis {
namespace {

const std::string kQuick = std::string(MM_TEST_DATA) + "/jam/quick_observables.csv";

TEST(JamEngineOutput, QuickSceneJamsInThePapersFrictionalRange) {
  JamOptions o;
  o.input = kQuick;
  o.fit.bootstrap = 20;
  const JamReport r = run_jam(o);
  // Phase 0 (compression of the initial gas to 0.5) is left out: phase 2 spans the wider range.
  EXPECT_EQ(r.segments, 2);
  EXPECT_NE(r.selection.find("phase 2"), std::string::npos) << r.selection;
  EXPECT_NEAR(r.nu_min, 0.5, 0.001);
  EXPECT_NEAR(r.nu_max, 0.82, 0.001);
  ASSERT_EQ(r.estimates.size(), 4u);
  for (const auto& e : r.estimates) {
    SCOPED_TRACE(e.name + ": " + e.message);
    ASSERT_TRUE(e.ok);
    // The paper: frictional samples jam at 0.56-0.58, lower with more cohesion (kc/k = 20 here).
    EXPECT_GT(e.phi_j, 0.53);
    EXPECT_LT(e.phi_j, 0.60);
  }
  // The onset lies on the rounded foot below the fits (finite strain rate): the fits' window was
  // moved up to where the pressure law's phi_J and the window start agree.
  EXPECT_LT(r.estimates[0].phi_j, r.estimates[1].phi_j);
  EXPECT_NE(r.estimates[1].message.find("window moved up"), std::string::npos);
  EXPECT_NEAR(r.estimates[1].window.lo, r.estimates[1].phi_j, 2e-4);
}

TEST(JamEngineOutput, PhaseSelection) {
  JamOptions o;
  o.input = kQuick;
  o.method = "onset";
  o.phase = 0;
  JamReport r = run_jam(o);
  EXPECT_EQ(r.selection, "phase 0 (given)");
  EXPECT_NEAR(r.nu_min, 0.3, 0.001);
  EXPECT_NEAR(r.nu_max, 0.5, 0.001);
  o.phase.reset();
  o.all_segments = true;
  r = run_jam(o);
  EXPECT_EQ(r.selection, "all segments");
  EXPECT_EQ(r.rows, 272 + 271);
  // The initial gas carries overlap pressure at nu = 0.3: with it the floor is meaningless.
  EXPECT_FALSE(r.estimates[0].ok);
}

TEST(JamEngineOutput, WidestRunWithoutPhaseColumn) {
  // No phase or phase_kind column: the branch comes from d(nu), its segments are contiguous runs.
  const auto path = mm::test::temp_path("mm_jam_runs.csv");
  {
    std::ofstream out(path);
    out << "nu,p_star\n";
    for (int i = 0; i <= 20; ++i) out << fmt::format("{},0\n", 0.3 + 0.01 * i);  // short run up
    for (int i = 1; i <= 5; ++i) out << fmt::format("{},0\n", 0.5 - 0.01 * i);   // down
    for (int i = 1; i <= 60; ++i) out << fmt::format("{},0\n", 0.45 + 0.005 * i); // long run up
  }
  JamOptions o;
  o.input = path.string();
  o.method = "onset";
  const JamReport r = run_jam(o);
  std::filesystem::remove(path);
  EXPECT_EQ(r.split_method, "d(nu)");
  EXPECT_EQ(r.segments, 2);
  EXPECT_EQ(r.rows, 60);
  EXPECT_NE(r.selection.find("rows 28-87"), std::string::npos) << r.selection;
}

// A non-finite nu says nothing about the direction of the branch: such rows are left out before
// the d(nu) split. They used to make the split drop the row after them too, which cut the branch
// into two segments of which only the wider was kept.
TEST(JamEngineOutput, NonFiniteNuRowsDoNotSplitTheBranch) {
  std::string text = "nu,p_star\n";
  for (int i = 0; i <= 100; ++i) {
    if (i == 40) text += "nan,0\n";
    if (i == 70) text += "inf,0\n";
    text += fmt::format("{},0\n", 0.5 + 0.003 * i);
  }
  const CsvTable table = CsvTable::parse(text, "<memory>");
  JamOptions o;
  JamReport r;
  const JammingCurve curve = branch_curve(table, o, r);
  EXPECT_EQ(r.split_method, "d(nu)");
  EXPECT_EQ(r.segments, 1);
  EXPECT_EQ(r.selection, "the whole branch");
  EXPECT_EQ(r.rows, 101);
  ASSERT_EQ(curve.nu.size(), 101u);
  EXPECT_DOUBLE_EQ(curve.nu.front(), 0.5);
  EXPECT_DOUBLE_EQ(curve.nu.back(), 0.8);
}

}  // namespace
}  // namespace mm::analysis
