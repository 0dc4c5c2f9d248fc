// The hysteretic normal law against the formulas of the paper (eq. 1-2) and Luding (2008).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sim/contact/force_curve.hpp"
#include "sim/contact/luding_normal.hpp"

using namespace mm::sim;

namespace {
ContactParams paper_params(double kc_over_k = 0.0) {
  ContactParams p;  // Table 1 defaults
  p.kc_over_k = kc_over_k;
  return p;
}
constexpr double a12 = 0.5 * 1.0 / 1.5;  // radii 0.5 and 1.0
}  // namespace

TEST(LudingNormalLaw, VirginLoadingHasSlopeK1) {
  const LudingPairLaw law(paper_params(), a12);
  double dm = 0.0;
  for (double d : {1e-4, 2e-3, 5e-3}) {
    EXPECT_NEAR(law.force(d, dm), law.k1 * d, 1e-9 * law.k1 * d);
    EXPECT_EQ(dm, d);
  }
}

TEST(LudingNormalLaw, DeltaMaxStarFollowsItsFormula) {
  const ContactParams p = paper_params();
  const LudingPairLaw law(p, a12);
  EXPECT_DOUBLE_EQ(law.delta_max_star, p.k / (p.k - p.k1()) * p.phi_f * 2.0 * a12);
}

TEST(LudingNormalLaw, UnloadingAndReloadingFollowK2OfEquation2) {
  const ContactParams p = paper_params();
  const LudingPairLaw law(p, a12);
  for (double frac : {0.1, 0.4, 0.8, 1.0, 1.5}) {
    const double peak = frac * law.delta_max_star;
    double dm = 0.0;
    const double f_peak = law.force(peak, dm);
    const double k2_expected = frac >= 1.0 ? p.k : p.k1() + (p.k - p.k1()) * frac;
    EXPECT_NEAR(law.k2(dm), k2_expected, 1e-9 * p.k);
    const double step = 0.05 * peak;
    const double f_down = law.force(peak - step, dm);  // unloading
    EXPECT_NEAR((f_peak - f_down) / step, k2_expected, 1e-6 * p.k) << "frac " << frac;
    const double f_down2 = law.force(peak - 2 * step, dm);
    const double f_up = law.force(peak - step, dm);  // reloading on the same line
    EXPECT_NEAR((f_up - f_down2) / step, k2_expected, 1e-6 * p.k);
    EXPECT_NEAR(f_up, f_down, 1e-9 * std::abs(f_peak));
  }
}

TEST(LudingNormalLaw, ZeroForceAtPlasticOverlapDelta0) {
  const ContactParams p = paper_params();
  const LudingPairLaw law(p, a12);
  const double peak = 0.6 * law.delta_max_star;
  double dm = 0.0;
  law.force(peak, dm);
  const double k2 = p.k1() + (p.k - p.k1()) * 0.6;
  const double delta0 = (1.0 - p.k1() / k2) * peak;
  EXPECT_NEAR(law.delta_0(dm), delta0, 1e-15);
  double dm2 = dm;
  EXPECT_NEAR(law.force(delta0, dm2), 0.0, 1e-9 * p.k * peak);
  EXPECT_GT(law.force(delta0 * 1.01, dm2), 0.0);
}

TEST(LudingNormalLaw, BeyondDeltaMaxStarTheLimitBranchHasSlopeK2hat) {
  const ContactParams p = paper_params();
  const LudingPairLaw law(p, a12);
  const double ds = law.delta_max_star;
  double dm = 0.0;
  const double f_star = law.force(ds, dm);
  EXPECT_NEAR(f_star, p.k1() * ds, 1e-9 * f_star);
  const double f1 = law.force(1.5 * ds, dm);
  const double f2 = law.force(2.0 * ds, dm);
  EXPECT_DOUBLE_EQ(dm, ds);  // capped
  EXPECT_NEAR((f1 - f_star) / (0.5 * ds), p.k, 1e-6 * p.k);
  EXPECT_NEAR((f2 - f1) / (0.5 * ds), p.k, 1e-6 * p.k);
  // Unloading from there returns along the same line (elastic limit branch).
  EXPECT_NEAR(law.force(1.5 * ds, dm), f1, 1e-9 * f1);
}

TEST(LudingNormalLaw, AdhesiveBranchIsReachedWhereFormulasPredict) {
  const ContactParams p = paper_params(0.5);
  const LudingPairLaw law(p, a12);
  const double peak = 0.7 * law.delta_max_star;
  double dm = 0.0;
  law.force(peak, dm);
  const double k2 = law.k2(dm), delta0 = law.delta_0(dm);
  // k2 (delta - delta0) = -kc delta  ->  delta_min = k2 delta0 / (k2 + kc)
  const double delta_min = k2 * delta0 / (k2 + p.kc());
  EXPECT_NEAR(law.delta_min(dm), delta_min, 1e-15);
  double dm_a = dm;
  const double above = law.force(1.001 * delta_min, dm_a);
  EXPECT_NEAR(above, k2 * (1.001 * delta_min - delta0), 1e-9 * std::abs(above));
  EXPECT_EQ(dm_a, dm);  // still on the un/reloading line
  double dm_b = dm;
  const double below = 0.8 * delta_min;
  EXPECT_NEAR(law.force(below, dm_b), -p.kc() * below, 1e-12 * p.kc() * below);
  EXPECT_LT(dm_b, dm);  // the history moved with the contact
  // The moved k2 line passes through the current point, so re-evaluating changes nothing.
  double dm_c = dm_b;
  EXPECT_NEAR(law.force(below, dm_c), -p.kc() * below, 1e-9 * p.kc() * below);
  EXPECT_NEAR(dm_c, dm_b, 1e-15);
  EXPECT_NEAR(law.k2(dm_b) * (below - law.delta_0(dm_b)), -p.kc() * below, 1e-9 * p.kc() * below);
}

TEST(LudingNormalLaw, ReloadingFromTheAdhesiveBranchHasSlopeK2) {
  const ContactParams p = paper_params(2.0);
  const LudingPairLaw law(p, a12);
  double dm = 0.0;
  law.force(0.9 * law.delta_max_star, dm);
  const double d = 0.5 * law.delta_min(dm);
  law.force(d, dm);  // on the adhesive branch
  const double k2 = law.k2(dm);
  const double f0 = law.force(d, dm);
  const double f1 = law.force(d * 1.05, dm);
  EXPECT_NEAR((f1 - f0) / (0.05 * d), k2, 1e-6 * k2);
}

TEST(LudingNormalLaw, MercuryDpmUpdateIsAvailableAndDiffersOnlyOnTheAdhesiveBranch) {
  ContactParams p = paper_params(1.0);
  p.adhesive_update = AdhesiveUpdate::current_k2;
  const LudingPairLaw merc(p, a12);
  const LudingPairLaw ours(paper_params(1.0), a12);
  double dm1 = 0, dm2 = 0;
  const double peak = 0.5 * ours.delta_max_star;
  EXPECT_DOUBLE_EQ(merc.force(peak, dm1), ours.force(peak, dm2));
  const double d = 0.5 * ours.delta_min(dm2);
  EXPECT_DOUBLE_EQ(merc.force(d, dm1), ours.force(d, dm2));  // both -kc d
  const double k2_before = ours.k1 + ours.slope * peak;
  EXPECT_NEAR(dm1, (k2_before + p.kc()) / (k2_before - p.k1()) * d, 1e-15);
  // With the k2 from before the move (stiffer than k2 at the moved history) the current-k2 update
  // moves delta_max further down than the consistent solution does.
  EXPECT_LT(dm1, dm2);
}

TEST(LudingNormalLaw, ForceIsContinuousAndIdempotentAlongRandomPaths) {
  std::mt19937_64 rng(20170704);
  for (double kc_over_k : {0.0, 1.0, 20.0}) {
    const ContactParams p = paper_params(kc_over_k);
    const LudingPairLaw law(p, a12);
    std::uniform_real_distribution<double> jump(-1.0, 1.0);
    double delta = 0.0, dm = 0.0, f_prev = 0.0;
    const double scale = 2.0 * law.delta_max_star;
    const double h = 1e-4 * law.delta_max_star;  // step of the path
    for (int i = 0; i < 200000; ++i) {
      delta += h * jump(rng) + 0.02 * h;  // drift so that the path visits large overlaps
      if (delta > scale) delta = scale;
      if (delta <= 0.0) { delta = 0.0; dm = 0.0; f_prev = 0.0; continue; }
      const double f = law.force(delta, dm);
      ASSERT_TRUE(std::isfinite(f));
      // |df| <= max slope * |d delta|: no jump anywhere on the path
      ASSERT_LE(std::abs(f - f_prev), std::max(p.k, p.kc()) * 1.0 * h + 1e-9 * p.k * scale)
          << "kc/k " << kc_over_k << " step " << i;
      double dm_again = dm;
      ASSERT_NEAR(law.force(delta, dm_again), f, 1e-9 * p.k * scale);
      ASSERT_NEAR(dm_again, dm, 1e-12 * scale);
      ASSERT_GE(f, -p.kc() * delta * (1 + 1e-12) - 1e-12);  // never below the adhesive limit
      ASSERT_LE(f, std::max(p.k1() * delta, law.k2(dm) * (delta - law.delta_0(dm))) + 1e-9);
      f_prev = f;
    }
  }
}

TEST(LudingNormalLaw, DissipatedEnergyOfALoopEqualsTheAnalyticArea) {
  // Load to delta_p < delta_max*, unload to zero force (kc = 0): the area between the k1 line and
  // the k2 line is (1/2) k1 delta_p^2 - (1/2) k1 delta_p (delta_p - delta_0) = (1/2) k1 delta_p delta_0.
  const ContactParams p = paper_params();
  const LudingPairLaw law(p, a12);
  const double peak = 0.5 * law.delta_max_star;
  std::vector<double> path;
  const int n = 20000;
  for (int i = 0; i <= n; ++i) path.push_back(peak * i / n);
  for (int i = n; i >= 0; --i) path.push_back(peak * i / n);
  const std::vector<double> f = hysteretic_force_curve(p, 0.5, 1.0, path);
  double work = 0.0;  // trapezoid: exact for piecewise-linear f where kinks fall on nodes
  for (std::size_t i = 1; i < path.size(); ++i) work += 0.5 * (f[i] + f[i - 1]) * (path[i] - path[i - 1]);
  double dm = 0;
  law.force(peak, dm);
  const double expected = 0.5 * p.k1() * peak * law.delta_0(dm);
  EXPECT_NEAR(work, expected, 2e-6 * expected);
}

TEST(LudingNormalLaw, AdhesiveLoopAreaMatchesPiecewiseIntegral) {
  // With adhesion, unloading to separation adds the area of the attractive triangle(s); we compare
  // the path integral with the integral of the piecewise formula evaluated independently.
  const ContactParams p = paper_params(1.0);
  const LudingPairLaw law(p, a12);
  const double peak = 0.5 * law.delta_max_star;
  double dm = 0;
  law.force(peak, dm);
  const double k1 = p.k1(), kc = p.kc(), k2 = law.k2(dm), d0 = law.delta_0(dm);
  const double dmin = law.delta_min(dm);
  // Work done on the contact: load (k1 line) + unload along k2 to delta_min + along -kc delta to 0.
  // (While on the adhesive branch the force is -kc delta exactly.)
  const double w_load = 0.5 * k1 * peak * peak;
  const double w_unload = -(0.5 * k2 * (peak - d0) * (peak - d0) - 0.5 * k2 * (dmin - d0) * (dmin - d0));
  const double w_adhesive = 0.5 * kc * dmin * dmin;  // integral of -kc x dx from dmin down to 0
  const double expected = w_load + w_unload + w_adhesive;
  std::vector<double> path;
  const int n = 40000;
  for (int i = 0; i <= n; ++i) path.push_back(peak * i / n);
  for (int i = n; i >= 1; --i) path.push_back(peak * i / n);
  const std::vector<double> f = hysteretic_force_curve(p, 0.5, 1.0, path);
  double work = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) work += 0.5 * (f[i] + f[i - 1]) * (path[i] - path[i - 1]);
  EXPECT_NEAR(work, expected, 1e-4 * expected);
}

TEST(LudingNormalLaw, ElasticLimitsReduceExactlyToTheLinearSpring) {
  ContactParams no_plasticity = paper_params(5.0);
  no_plasticity.k1_over_k = 1.0;
  ContactParams no_flow = paper_params(5.0);
  no_flow.phi_f = 0.0;
  for (const ContactParams& p : {no_plasticity, no_flow}) {
    const LudingPairLaw law(p, a12);
    EXPECT_TRUE(law.elastic);
    double dm = 0.0;
    for (double d : {1e-5, 1e-2, 0.3 * a12, 1e-3})  // includes unloading
      EXPECT_EQ(law.force(d, dm), p.k * d);
  }
}

TEST(LudingNormalLaw, ContactEndsAtZeroOverlapAndForgetsItsHistory) {
  const ContactParams p = paper_params(1.0);
  const std::vector<double> path{0.01, 0.02, 0.005, -0.001, 0.005};
  const std::vector<double> f = hysteretic_force_curve(p, 1.0, 1.0, path);
  EXPECT_EQ(f[3], 0.0);
  EXPECT_NEAR(f[4], p.k1() * 0.005, 1e-9);  // virgin loading again
}

TEST(LudingNormalLaw, ExtremeCohesionAndLargeOverlapsStayFinite) {
  const ContactParams p = paper_params(20.0);
  const LudingPairLaw law(p, a12);
  double dm = 0.0;
  double f_prev = 0.0;
  for (int i = 1; i <= 1000; ++i) {  // virgin loading to 0.3 a12: repulsive, increasing
    const double d = 0.3 * a12 * i / 1000;
    const double f = law.force(d, dm);
    ASSERT_TRUE(std::isfinite(f));
    ASSERT_GT(f, 0.0);
    ASSERT_GT(f, f_prev);
    f_prev = f;
  }
  for (int i = 1000; i >= 1; --i) {
    const double d = 0.3 * a12 * i / 1000;
    const double f = law.force(d, dm);
    ASSERT_TRUE(std::isfinite(f));
    ASSERT_GE(f, -p.kc() * d * (1 + 1e-12));
  }
}

TEST(LudingNormalLaw, ElasticEnergyIsTheWorkOfUnloadingToSeparation) {
  const ContactParams p = paper_params(2.0);
  const LudingPairLaw law(p, a12);
  double dm = 0.0;
  const double peak = 0.8 * law.delta_max_star;
  law.force(peak, dm);
  for (double delta : {0.9 * peak, 0.5 * peak, 0.3 * law.delta_min(dm)}) {
    // integrate the force while unloading from delta to 0 on a copy of the history
    double h = dm;
    const int n = 100000;
    double work = 0.0, f_prev = law.force(delta, h);
    for (int i = 1; i <= n; ++i) {
      const double d = delta * (1.0 - static_cast<double>(i) / n);
      const double f = d > 0 ? law.force(d, h) : 0.0;
      work += 0.5 * (f + f_prev) * delta / n;
      f_prev = f;
    }
    double h2 = dm;
    law.force(delta, h2);
    EXPECT_NEAR(law.elastic_energy(delta, h2), work, 1e-6 * std::abs(work) + 1e-12) << delta;
  }
}

TEST(LudingNormalLaw, PairFactoryIsBitIdenticalToTheConstructor) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> radius(0.05, 3.0);
  for (double k1 : {0.5, 0.666, 1.0})
    for (double phi_f : {0.0, 0.05}) {
      ContactParams p = paper_params(20.0);
      p.k1_over_k = k1;
      p.phi_f = phi_f;
      const LudingPairFactory factory(p);
      for (int trial = 0; trial < 200; ++trial) {
        const double a1 = radius(rng), a2 = radius(rng), pair = a1 * a2 / (a1 + a2);
        const LudingPairLaw want(p, pair), got = factory(pair);
        EXPECT_EQ(got.delta_max_star, want.delta_max_star);
        EXPECT_EQ(got.slope, want.slope);
        EXPECT_EQ(got.elastic, want.elastic);
        EXPECT_EQ(got.k1, want.k1);
        EXPECT_EQ(got.k2hat, want.k2hat);
        EXPECT_EQ(got.kc, want.kc);
      }
    }
}
