// The jamming laws, their gradients, the least-squares covariance and the noise floor, each
// against an analytic or independently computed result.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/jamming/jamming_laws.hpp"
#include "analysis/jamming/least_squares.hpp"
#include "analysis/jamming/pressure_onset.hpp"

namespace mm::analysis {
namespace {

template <class Law, std::size_t N>
void expect_gradient_matches_differences(double nu, const double (&p)[N]) {
  const auto g = Law::gradient(nu, p);
  for (std::size_t j = 0; j < N; ++j) {
    double up[N], down[N];
    std::copy(p, p + N, up);
    std::copy(p, p + N, down);
    const double h = 1e-6 * std::max(1.0, std::abs(p[j]));
    up[j] += h;
    down[j] -= h;
    const double numeric = (Law::value(nu, up) - Law::value(nu, down)) / (2 * h);
    EXPECT_NEAR(g[j], numeric, 1e-6 * std::max(1.0, std::abs(numeric))) << "parameter " << j;
  }
}

TEST(JammingLaws, PressureLawIsZeroBelowJammingAndGdlAbove) {
  const double p[3] = {0.64, 0.3, 0.2};
  EXPECT_EQ(PressureLaw::value(0.60, p), 0.0);
  EXPECT_EQ(PressureLaw::value(0.64, p), 0.0);
  const double x = 0.70 / 0.64 - 1;
  EXPECT_DOUBLE_EQ(PressureLaw::value(0.70, p), 0.3 * x * (1 - 0.2 * x));
  expect_gradient_matches_differences<PressureLaw>(0.70, p);
  expect_gradient_matches_differences<PressureLaw>(0.80, p);
}

TEST(JammingLaws, CoordinationLawIsC0AtJamming) {
  const double p[4] = {0.57, 4.0, 6.0, 0.5};
  EXPECT_EQ(CoordinationLaw::value(0.57, p), 4.0);
  EXPECT_DOUBLE_EQ(CoordinationLaw::value(0.57 * 1.04, p), 4.0 + 6.0 * 0.2);
  expect_gradient_matches_differences<CoordinationLaw>(0.60, p);
  expect_gradient_matches_differences<CoordinationLaw>(0.75, p);
}

TEST(LeastSquares, StraightLineMatchesTheOrdinaryLeastSquaresFormulas) {
  // y = a + b x: the optimum and covariance s^2 (X^T X)^-1 are known in closed form.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.1);
  const int n = 50;
  LeastSquaresProblem problem;
  problem.y.resize(n);
  problem.weight = Eigen::VectorXd::Ones(n);
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) {
    x[i] = i / 10.0;
    problem.y[i] = 1.5 + 0.7 * x[i] + noise(rng);
  }
  problem.model = [&x](const Eigen::VectorXd& p, Eigen::VectorXd& f, Eigen::MatrixXd* jac) {
    f = (p[0] + p[1] * x.array()).matrix();
    if (jac) {
      jac->resize(x.size(), 2);
      jac->col(0).setOnes();
      jac->col(1) = x;
    }
  };
  const LeastSquaresFit fit = least_squares(problem, Eigen::Vector2d(0, 0));
  ASSERT_TRUE(fit.ok) << fit.message;
  Eigen::MatrixXd design(n, 2);
  design.col(0).setOnes();
  design.col(1) = x;
  const Eigen::Vector2d exact = (design.transpose() * design).ldlt().solve(design.transpose() * problem.y);
  const double s2 = (design * exact - problem.y).squaredNorm() / (n - 2);
  const Eigen::Matrix2d cov = (design.transpose() * design).inverse() * s2;
  EXPECT_NEAR(fit.params[0], exact[0], 1e-9);
  EXPECT_NEAR(fit.params[1], exact[1], 1e-9);
  EXPECT_NEAR(fit.covariance(0, 0), cov(0, 0), 1e-9 * cov(0, 0));
  EXPECT_NEAR(fit.covariance(0, 1), cov(0, 1), 1e-9 * std::abs(cov(0, 1)));
  // The residual bootstrap's spread of the slope agrees with the covariance sigma.
  const BootstrapResult boot = residual_bootstrap(problem, fit, 400, 3, 1);
  ASSERT_EQ(boot.succeeded, 400);
  EXPECT_NEAR(boot.standard_deviation(), std::sqrt(cov(1, 1)), 0.15 * std::sqrt(cov(1, 1)));
  EXPECT_LT(boot.quantile(0.025), fit.params[1]);
  EXPECT_GT(boot.quantile(0.975), fit.params[1]);
}

TEST(LeastSquares, TooFewPointsFailWithAReason) {
  LeastSquaresProblem problem;
  problem.y = Eigen::Vector2d(1, 2);
  problem.weight = Eigen::Vector2d(1, 1);
  problem.model = [](const Eigen::VectorXd& p, Eigen::VectorXd& f, Eigen::MatrixXd*) {
    f = Eigen::Vector2d(p[0], p[1] + p[2]);
  };
  const LeastSquaresFit fit = least_squares(problem, Eigen::Vector3d(0, 0, 0));
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.message.find("too few"), std::string::npos);
  // A line through n noisy points: its sigma needs kMinResidualDof residual degrees of freedom.
  for (const int n : {2 + kMinResidualDof - 1, 2 + kMinResidualDof}) {
    LeastSquaresProblem line;
    line.y.resize(n);
    for (int i = 0; i < n; ++i) line.y[i] = 1.0 + 2.0 * i + ((i * 7) % 3 - 1) * 0.01;
    line.weight = Eigen::VectorXd::Ones(n);
    line.model = [n](const Eigen::VectorXd& p, Eigen::VectorXd& f, Eigen::MatrixXd* jac) {
      f.resize(n);
      if (jac) jac->resize(n, 2);
      for (int i = 0; i < n; ++i) {
        f[i] = p[0] + p[1] * i;
        if (jac) (*jac)(i, 0) = 1.0, (*jac)(i, 1) = i;
      }
    };
    const LeastSquaresFit l = least_squares(line, Eigen::Vector2d(0, 0));
    EXPECT_EQ(l.ok, n == 2 + kMinResidualDof) << n << " points: " << l.message;
  }
}

TEST(PressureOnset, NoiseFloorIsMedianPlusKScaledMad) {
  // Lowest 5 points (the minimum): 1, 2, 3, 4, 100 -> median 3, MAD = median(2,1,0,1,97) = 1.
  const std::vector<double> p{1, 2, 3, 4, 100, 7, 8, 9};
  EXPECT_DOUBLE_EQ(pressure_noise_floor(p, 0.1, 5.0), 3 + 5 * 1.4826);
  EXPECT_EQ(first_above_floor({0, 0, 5, 0, 5, 5, 5}, 1.0, 3), 4);
  EXPECT_EQ(first_above_floor({0, 0, 5, 0, 5, 5, 5}, 1.0, 1), 2);
  EXPECT_EQ(first_above_floor({0, 0, 0}, 1.0, 3), -1);
}

TEST(PressureOnset, OnsetLiesBetweenTheLastQuietAndTheFirstLoadedPoint) {
  JammingCurve curve;
  for (int i = 0; i < 100; ++i) {
    curve.nu.push_back(0.5 + 0.002 * i);
    curve.p.push_back(i < 60 ? 1e-6 * ((i * 7) % 5) : 0.01 * (i - 59));
  }
  const JammingEstimate e = pressure_onset(curve);
  ASSERT_TRUE(e.ok) << e.message;
  EXPECT_NEAR(e.phi_j, 0.5 + 0.002 * 59.5, 1e-12);
  // The rise P = 0.01 (i - 59) extrapolates to zero at point 59: one spacing before detection.
  EXPECT_NEAR(e.rise_width, 0.002, 1e-6);
  EXPECT_NEAR(e.sigma, std::hypot(0.002 / std::sqrt(12.0), e.rise_width), 1e-12);
  EXPECT_EQ(e.floor_variants.size(), 9u);
  EXPECT_DOUBLE_EQ(e.floor_spread, 0.0);
}

// A step in P* has no rise to measure: the line through the flat points after it reached the
// quiet level far below the data, and sigma came out as 6e10. Now the rise width is left out,
// and the message says so.
TEST(PressureOnset, AStepHasNoRiseWidthAndAFiniteSigma) {
  JammingCurve curve;
  for (int i = 0; i < 100; ++i) {
    curve.nu.push_back(0.5 + 0.002 * i);
    curve.p.push_back(i < 60 ? 1e-6 * ((i * 7) % 5) : 0.01 + 1e-9 * ((i * 3) % 7));
  }
  const JammingEstimate e = pressure_onset(curve);
  ASSERT_TRUE(e.ok) << e.message;
  EXPECT_NEAR(e.phi_j, 0.5 + 0.002 * 59.5, 1e-12);
  EXPECT_TRUE(std::isnan(e.rise_width)) << e.rise_width;
  EXPECT_NEAR(e.sigma, 0.002 / std::sqrt(12.0), 1e-12);
  EXPECT_NE(e.message.find("no rise width"), std::string::npos) << e.message;
}

}  // namespace
}  // namespace mm::analysis
