// Measurement, not a check (disabled by default; run with --gtest_also_run_disabled_tests
// --gtest_filter='*Statistics*'): how well each estimator recovers the known phi_J over many
// noise realisations, and whether its stated sigma is honest. The numbers go to
// docs/jamming-analysis.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>

#include "analysis/jamming/jam_analysis.hpp"
#include "synthetic_jamming.hpp"

namespace mm::analysis {
namespace {

struct Tally {
  std::vector<double> err, sigma, ratio, spread;
  int failed = 0;
};

TEST(JammingStatistics, DISABLED_RecoveryOverNoiseRealisations) {
  struct Scenario {
    const char* name;
    testing::SyntheticLaw law;
    int points;
    testing::SyntheticNoise noise;
  };
  const testing::SyntheticNoise base{};
  testing::SyntheticNoise relative{};
  relative.p_above = 2e-5;
  relative.p_relative = 0.03;
  const Scenario scenarios[] = {
      {"frictionless, 400 pts, abs. noise", testing::kFrictionless, 400, base},
      {"frictional, 400 pts, abs. noise", testing::kFrictional, 400, base},
      {"frictionless, 400 pts, 3% rel. noise", testing::kFrictionless, 400, relative},
      {"frictional, 100 pts, abs. noise", testing::kFrictional, 100, base},
  };
  const int seeds = 50;
  FitOptions fit;
  fit.bootstrap = 100;
  for (const auto& s : scenarios) {
    std::map<std::string, Tally> tally;
    for (int seed = 1; seed <= seeds; ++seed) {
      const JammingCurve curve = testing::synthetic_curve(s.law, 0.5, 0.82, s.points, s.noise,
                                                          static_cast<std::uint64_t>(seed) * 7919);
      fit.seed = static_cast<std::uint64_t>(seed);
      for (const auto& e : estimate_jamming(curve, "all", {}, fit)) {
        Tally& t = tally[e.name];
        if (!e.ok) {
          ++t.failed;
          continue;
        }
        t.err.push_back(e.phi_j - s.law.phi_j);
        t.sigma.push_back(e.sigma);
        if (std::isfinite(e.bootstrap_sigma)) t.ratio.push_back(e.bootstrap_sigma / e.sigma);
        if (std::isfinite(e.window_spread)) t.spread.push_back(e.window_spread);
      }
    }
    fmt::print("\n{} (phi_J = {}), {} realisations\n", s.name, s.law.phi_j, seeds);
    fmt::print("| estimator | failed | mean error | rms error | mean sigma | within 1/2/3 sigma | "
               "bootstrap/cov sigma (median) | mean window spread |\n");
    for (const char* name : {"onset", "pressure", "coordination", "joint"}) {
      Tally& t = tally[name];
      const double n = static_cast<double>(t.err.size());
      double mean = 0, ms = 0, msig = 0;
      int w1 = 0, w2 = 0, w3 = 0;
      for (std::size_t i = 0; i < t.err.size(); ++i) {
        mean += t.err[i] / n;
        ms += t.err[i] * t.err[i] / n;
        msig += t.sigma[i] / n;
        const double z = std::abs(t.err[i]) / t.sigma[i];
        w1 += z < 1;
        w2 += z < 2;
        w3 += z < 3;
      }
      std::sort(t.ratio.begin(), t.ratio.end());
      double spread = 0;
      for (double v : t.spread) spread += v / static_cast<double>(t.spread.size());
      fmt::print("| {} | {} | {:+.5f} | {:.5f} | {:.5f} | {:.0f}% / {:.0f}% / {:.0f}% | {} | {} |\n",
                 name, t.failed, mean, std::sqrt(ms), msig, 100 * w1 / n, 100 * w2 / n, 100 * w3 / n,
                 t.ratio.empty() ? "-" : fmt::format("{:.2f}", t.ratio[t.ratio.size() / 2]),
                 t.spread.empty() ? "-" : fmt::format("{:.5f}", spread));
    }
  }
}

}  // namespace
}  // namespace mm::analysis
