// Every estimator recovers the known phi_J of synthetic curves within its stated uncertainty.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "analysis/jamming/fit_report.hpp"
#include "analysis/jamming/jam_analysis.hpp"
#include "analysis/jamming/jamming_fits.hpp"
#include "analysis/jamming/jamming_laws.hpp"
#include "analysis/jamming/least_squares.hpp"
#include "synthetic_jamming.hpp"

namespace mm::analysis {
namespace {

using testing::SyntheticLaw;

struct Case {
  const char* name;
  SyntheticLaw law;
};

class JammingRecovery : public ::testing::TestWithParam<Case> {};

TEST_P(JammingRecovery, EveryEstimatorWithinThreeSigma) {
  const SyntheticLaw law = GetParam().law;
  const JammingCurve curve = testing::synthetic_curve(law, 0.5, 0.82, 400, {}, 11);
  FitOptions fit;
  fit.bootstrap = 100;
  const auto estimates = estimate_jamming(curve, "all", {}, fit);
  ASSERT_EQ(estimates.size(), 4u);
  for (const auto& e : estimates) {
    SCOPED_TRACE(summary_line(e));
    ASSERT_TRUE(e.ok) << e.message;
    EXPECT_LT(e.sigma, 0.005);
    EXPECT_GT(e.sigma, 0.0);
    EXPECT_LT(std::abs(e.phi_j - law.phi_j), 3 * e.sigma);
    if (e.name == "onset") continue;
    // The covariance and the bootstrap agree within a factor of 2.
    EXPECT_GE(e.bootstrap_succeeded, 90);
    EXPECT_LT(e.bootstrap_sigma, 2 * e.sigma);
    EXPECT_GT(e.bootstrap_sigma, 0.5 * e.sigma);
    EXPECT_LT(e.interval68[0], e.phi_j);
    EXPECT_GT(e.interval68[1], e.phi_j);
    EXPECT_LE(e.interval95[0], e.interval68[0]);
    EXPECT_GE(e.interval95[1], e.interval68[1]);
    EXPECT_EQ(e.parameters.front().name, "phi_J");
  }
  // The fitted laws' other parameters come back too.
  const auto& joint = estimates[3].parameters;
  EXPECT_NEAR(joint[1].value, law.p0, 4 * joint[1].sigma);
  EXPECT_NEAR(joint[3].value, law.c0, 4 * joint[3].sigma);
  EXPECT_NEAR(joint[5].value, law.beta, 4 * joint[5].sigma);
}

INSTANTIATE_TEST_SUITE_P(Synthetic, JammingRecovery,
                         ::testing::Values(Case{"frictionless", testing::kFrictionless},
                                           Case{"frictional", testing::kFrictional}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(JammingRecovery, WindowVariantsReportTheWindowEffect) {
  const JammingCurve curve = testing::synthetic_curve(testing::kFrictionless, 0.5, 0.82, 400, {}, 5);
  FitOptions fit;
  fit.bootstrap = 0;
  const auto estimates = estimate_jamming(curve, "pressure", {}, fit);
  ASSERT_EQ(estimates.size(), 2u);
  const JammingEstimate& p = estimates[1];
  ASSERT_TRUE(p.ok) << p.message;
  ASSERT_EQ(p.window_variants.size(), fit.lo_offsets.size() * fit.widths.size());
  for (const auto& v : p.window_variants) {
    EXPECT_TRUE(v.ok) << v.message;
    EXPECT_GT(v.points, 10);
    EXPECT_LT(std::abs(v.phi_j - testing::kFrictionless.phi_j), 3 * v.sigma + 1e-4);
  }
  // The law is exact here, so the window moves phi_J only by noise: a few sigma at most.
  EXPECT_GT(p.window_spread, 0.0);
  EXPECT_LT(p.window_spread, 3 * p.sigma);
  // The default window starts at the onset and is window_width wide.
  EXPECT_DOUBLE_EQ(p.window.lo, estimates[0].phi_j);
  EXPECT_DOUBLE_EQ(p.window.hi, estimates[0].phi_j + fit.window_width);
}

TEST(JammingRecovery, AWrongLawShowsAsAWindowEffect) {
  // A curve whose pressure grows like x^1.5 is not the law: phi_J then depends on the window,
  // and the spread says so (much larger than for the exact law above).
  JammingCurve curve;
  for (int i = 0; i < 400; ++i) {
    const double nu = 0.5 + 0.32 * i / 399.0, x = nu / 0.648 - 1;
    curve.nu.push_back(nu);
    curve.p.push_back(x > 0 ? 0.35 * std::pow(x, 1.5) : 0.0);
  }
  FitOptions fit;
  fit.bootstrap = 0;
  const auto estimates = estimate_jamming(curve, "pressure", {}, fit);
  ASSERT_TRUE(estimates[1].ok) << estimates[1].message;
  EXPECT_GT(estimates[1].window_spread, 0.002);
}

TEST(JammingRecovery, SameSeedSameResult) {
  const JammingCurve curve = testing::synthetic_curve(testing::kFrictional, 0.5, 0.82, 200, {}, 3);
  FitOptions fit;
  fit.bootstrap = 30;
  fit.seed = 42;
  const auto a = estimate_jamming(curve, "coordination", {}, fit);
  const auto b = estimate_jamming(curve, "coordination", {}, fit);
  ASSERT_TRUE(a[1].ok) << a[1].message;
  EXPECT_EQ(a[1].interval95, b[1].interval95);
  EXPECT_EQ(a[1].phi_j, b[1].phi_j);
}

TEST(JammingRecovery, FailedEstimatorsAreReportedNotHidden) {
  // No jamming in range: the pressure stays at its noise floor.
  const JammingCurve curve = testing::synthetic_curve(testing::kFrictionless, 0.5, 0.6, 100, {}, 2);
  const auto estimates = estimate_jamming(curve, "all", {}, {});
  ASSERT_EQ(estimates.size(), 4u);
  for (const auto& e : estimates) {
    EXPECT_FALSE(e.ok) << e.name;
    EXPECT_FALSE(e.message.empty()) << e.name;
  }
  EXPECT_THROW(estimate_jamming(curve, "median", {}, {}), std::invalid_argument);
  JamReport report;
  report.estimates = estimates;
  const std::string json = fit_report_json(report);
  EXPECT_NE(json.find("\"status\": \"failed\""), std::string::npos);
  EXPECT_NE(json.find("never rises above the noise floor"), std::string::npos);
  EXPECT_EQ(json.find("nan"), std::string::npos);  // JSON has no NaN: null
}

// A branch that starts jammed cannot place phi_J: the fits used to extrapolate below the data
// with a sigma of a few 1e-4 (0.6461 +- 0.0010 from data starting at 0.66, truth 0.648). Any
// estimate below the branch's first point now fails, saying so; the same curve from below
// jamming still gives every estimate.
TEST(JammingRecovery, ABranchThatStartsJammedGivesNoPhiJBelowItsData) {
  const testing::SyntheticLaw law = testing::kFrictionless;
  const double first = law.phi_j + 0.012;
  const JammingCurve curve = testing::synthetic_curve(law, first, 0.82, 300, {}, 7);
  const auto estimates = estimate_jamming(curve, "all", {}, {});
  ASSERT_EQ(estimates.size(), 4u);
  int below = 0;
  for (const auto& e : estimates) {
    SCOPED_TRACE(summary_line(e));
    if (e.ok) {
      EXPECT_GE(e.phi_j, curve.nu.front());  // whatever is reported lies within the data
    } else if (e.message.find("lies below the branch's first point") != std::string::npos) {
      ++below;
    }
  }
  EXPECT_GE(below, 2);  // the pressure and joint fits at least, which extrapolated
  const JammingCurve full = testing::synthetic_curve(law, 0.5, 0.82, 400, {}, 7);
  for (const auto& e : estimate_jamming(full, "all", {}, {})) EXPECT_TRUE(e.ok) << summary_line(e);
}

// A branch that starts just below jamming (0.008 below, 13 of its 300 points) has no quiet floor:
// its lowest 15 % climb the rise, and a floor set on them put the onset at 0.6909 +- 0.0842
// (truth 0.648), and the fits' default window from there. The onset now fails, saying why, and
// the fits start from the branch's first point and recover phi_J; a branch that starts jammed
// gets no onset either.
TEST(JammingRecovery, ABranchWithoutAQuietFloorGetsNoOnsetButItsFits) {
  const testing::SyntheticLaw law = testing::kFrictionless;
  const JammingCurve curve = testing::synthetic_curve(law, law.phi_j - 0.008, 0.82, 300, {}, 7);
  const auto estimates = estimate_jamming(curve, "all", {}, {});
  ASSERT_EQ(estimates.size(), 4u);
  EXPECT_FALSE(estimates[0].ok) << summary_line(estimates[0]);
  EXPECT_TRUE(estimates[0].floor_rises);
  EXPECT_NE(estimates[0].message.find("are not a noise floor"), std::string::npos) << estimates[0].message;
  for (std::size_t k = 1; k < estimates.size(); ++k) {
    const JammingEstimate& e = estimates[k];
    SCOPED_TRACE(summary_line(e));
    ASSERT_TRUE(e.ok) << e.message;
    EXPECT_NE(e.message.find("window from the branch's first point"), std::string::npos);
    EXPECT_LT(std::abs(e.phi_j - law.phi_j), 3 * std::sqrt(e.sigma * e.sigma + e.window_spread * e.window_spread));
  }
  const JammingCurve jammed = testing::synthetic_curve(law, law.phi_j + 0.012, 0.82, 300, {}, 7);
  const JammingEstimate onset = estimate_jamming(jammed, "onset", {}, {})[0];
  EXPECT_FALSE(onset.ok) << summary_line(onset);
  EXPECT_TRUE(onset.floor_rises);
  // A floor that is noise, or a cooling gas whose pressure falls, is still a floor.
  const JammingCurve quiet = testing::synthetic_curve(law, 0.5, 0.6, 100, {}, 2);
  EXPECT_FALSE(estimate_jamming(quiet, "onset", {}, {})[0].floor_rises);
  JammingCurve cooling = testing::synthetic_curve(law, 0.3, 0.82, 400, {}, 3);
  for (std::size_t i = 0; i < cooling.p.size(); ++i) cooling.p[i] += 0.03 * std::exp(-cooling.nu[i] / 0.01 + 30);
  const JammingEstimate cooled = estimate_jamming(cooling, "onset", {}, {})[0];
  EXPECT_FALSE(cooled.floor_rises) << cooled.message;
}

// A sparse observables file (18 rows from 0.30 to 0.72, as the benchmark scene writes) leaves 4
// points in the default window. The 3-parameter pressure law went through them and reported
// phi_J = 0.5999 +- 0.0000, a sigma from one residual degree of freedom; the coordination law
// (beta held) the same. Such fits now fail and say how many points they need.
TEST(JammingRecovery, AFitWithTooFewResidualsGivesNoSigma) {
  const testing::SyntheticLaw law = testing::kFrictionless;
  const JammingCurve sparse = testing::synthetic_curve(law, 0.3, 0.72, 28, {}, 4);
  FitOptions fit;
  fit.bootstrap = 0;
  const auto estimates = estimate_jamming(sparse, "all", {}, fit);
  ASSERT_EQ(estimates.size(), 4u);
  ASSERT_TRUE(estimates[0].ok) << estimates[0].message;
  EXPECT_GT(estimates[1].points, 3);  // more points than the pressure law's parameters ...
  EXPECT_LT(estimates[1].points, 3 + kMinResidualDof);  // ... but too few residuals
  for (std::size_t k = 1; k < estimates.size(); ++k) {
    SCOPED_TRACE(summary_line(estimates[k]));
    EXPECT_FALSE(estimates[k].ok);
    if (k < 3) {
      EXPECT_NE(estimates[k].message.find("too few"), std::string::npos);
    }
  }
  // With 5 more points in the window than parameters, the pressure law fits.
  const JammingCurve enough = testing::synthetic_curve(law, 0.3, 0.72, 60, {}, 4);
  const JammingEstimate p = fit_pressure_law(enough, {0.648, 0.72}, 0.648, 0, 1);
  ASSERT_GE(p.points, 3 + kMinResidualDof);
  EXPECT_TRUE(p.ok) << p.message;
  EXPECT_LT(std::abs(p.phi_j - law.phi_j), 3 * p.sigma + 1e-4);
}

TEST(JammingRecovery, CoordinationFitDropsAWindowPointBelowJamming) {
  // Exact law above phi_J = 0.6; the window starts at one unjammed point (C0 - 0.3) below it.
  JammingCurve curve;
  const double law[4] = {0.6, 5.0, 7.0, 0.5};
  for (int i = 0; i <= 100; ++i) {
    const double nu = 0.5995 + 0.002 * i;
    curve.nu.push_back(nu);
    curve.p.push_back(0.0);
    curve.c.push_back(nu < 0.6 ? 4.7 : CoordinationLaw::value(nu, law));
  }
  const JammingEstimate e = fit_coordination_law(curve, {0.5995, 0.7}, 0.6, 0, 1);
  ASSERT_TRUE(e.ok) << e.message;
  EXPECT_NE(e.message.find("dropped the 1 lowest point"), std::string::npos) << e.message;
  EXPECT_GT(e.window.lo, 0.5995);
  EXPECT_NEAR(e.phi_j, 0.6, 1e-6);
  EXPECT_NEAR(e.parameters[3].value, 0.5, 1e-4);
}

// A window with fewer points than the coordination law's 4 parameters (none, one, or a finite
// C on none of them) fails that fit with a reason; it used to read the first point of an empty
// window (a null reference: a segfault of `micromacro jam`).
TEST(JammingRecovery, WindowsWithTooFewPointsFailTheFitsWithAReason) {
  const JammingCurve curve = testing::synthetic_curve(testing::kFrictionless, 0.5, 0.82, 400, {}, 5);
  const FitWindow windows[] = {{0.9, 0.95}, {-1.0, -0.5}, {0.7, 0.7 + 1e-6}, {0.7, 0.7016}};
  for (const FitWindow& w : windows) {
    SCOPED_TRACE(fmt::format("window {}-{}", w.lo, w.hi));
    const JammingEstimate c = fit_coordination_law(curve, w, w.lo, 0, 1);
    EXPECT_FALSE(c.ok);
    EXPECT_NE(c.message.find("too few"), std::string::npos) << c.message;
    FitOptions fit;
    fit.window = w;
    fit.bootstrap = 0;
    const auto all = estimate_jamming(curve, "all", {}, fit);
    ASSERT_EQ(all.size(), 4u);
    for (std::size_t k = 1; k < all.size(); ++k) EXPECT_FALSE(all[k].ok) << all[k].name;
  }
  JammingCurve no_c = curve;
  std::fill(no_c.c.begin(), no_c.c.end(), kNaN);
  FitOptions fit;
  fit.bootstrap = 0;
  const auto e = estimate_jamming(no_c, "joint", {}, fit);
  ASSERT_EQ(e.size(), 4u);
  EXPECT_FALSE(e[2].ok);
  EXPECT_NE(e[2].message.find("holds 0 point(s)"), std::string::npos) << e[2].message;
  EXPECT_FALSE(e[3].ok);
}

// Jamming at the top of the data: the default window holds a few points, and the variants that
// start up to 0.01 higher hold one or none. Those variants fail and stay out of the spread.
TEST(JammingRecovery, VariantWindowsWithTooFewPointsAreLeftOutOfTheSpread) {
  const JammingCurve curve = testing::synthetic_curve(testing::kFrictionless, 0.5, 0.65, 400, {}, 5);
  FitOptions fit;
  fit.bootstrap = 0;
  const auto all = estimate_jamming(curve, "all", {}, fit);
  ASSERT_EQ(all.size(), 4u);
  const JammingEstimate& c = all[2];
  ASSERT_EQ(c.name, "coordination");
  ASSERT_FALSE(c.window_variants.empty());
  int failed = 0;
  for (const WindowVariant& v : c.window_variants)
    if (!v.ok) {
      ++failed;
      EXPECT_FALSE(v.message.empty());
    }
  EXPECT_GT(failed, 0);
  // The spread is over the successful variants only: finite when one succeeded, else NaN.
  const bool any_ok = std::any_of(c.window_variants.begin(), c.window_variants.end(),
                                  [](const WindowVariant& v) { return v.ok; });
  EXPECT_EQ(std::isfinite(c.window_spread), any_ok);
}

}  // namespace
}  // namespace mm::analysis
