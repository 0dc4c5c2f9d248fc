#pragma once
// Weighted nonlinear least squares with Eigen's Levenberg-Marquardt (MINPACK lmder port), the
// covariance s^2 (J^T J)^-1 at the optimum, and a seeded residual bootstrap.
//
// A problem is data y_i with weights w_i, grouped (a joint fit of two curves has two groups),
// and a model f(params) with its Jacobian. Residuals are r_i = w_i (f_i - y_i).
#include <Eigen/Dense>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace mm::analysis {

struct LeastSquaresProblem {
  Eigen::VectorXd y;       // data
  Eigen::VectorXd weight;  // 1/sigma_i (all ones for an unweighted fit)
  std::vector<int> group;  // residuals are resampled within their group; empty: one group
  // f(params) at every data point, and if jacobian != nullptr, df_i/dparams_j.
  std::function<void(const Eigen::VectorXd& params, Eigen::VectorXd& f, Eigen::MatrixXd* jacobian)>
      model;
};

struct LeastSquaresFit {
  bool ok = false;
  std::string message;          // why it failed, or the optimiser's stopping reason
  Eigen::VectorXd params;
  Eigen::MatrixXd covariance;   // s^2 (J^T J)^-1, s^2 = sum r^2 / (n - p)
  Eigen::VectorXd prediction;   // f(params)
  double chi2 = 0.0;            // sum of squared weighted residuals
  int dof = 0;                  // n - p
  int evaluations = 0;
  Eigen::VectorXd sigmas() const { return covariance.diagonal().cwiseSqrt(); }
};

// A fit's sigma comes from its residuals (s^2 = chi2 / (n - p)): with one or two residual degrees
// of freedom s^2 means nothing, and a law through as many points as it has parameters reported
// phi_J = 0.5999 +- 0.0000 from 4 points of a sparse observables file. So a fit needs
// n >= p + kMinResidualDof points.
inline constexpr int kMinResidualDof = 5;

// Minimises sum_i r_i^2 from `start`. Fails (ok = false, message says why) when n < p +
// kMinResidualDof, when the optimiser stops without converging, or when J^T J is singular at the
// optimum.
LeastSquaresFit least_squares(const LeastSquaresProblem& problem, const Eigen::VectorXd& start);

struct BootstrapResult {
  int requested = 0;
  int succeeded = 0;
  std::vector<double> values;  // the bootstrap replicas of the chosen parameter, sorted
  double quantile(double q) const;  // linear interpolation between order statistics
  double standard_deviation() const;
};

// Residual bootstrap: y*_i = f_i + e_j, e_j drawn with replacement from the (leverage-inflated,
// sqrt(n/(n-p))) raw residuals y - f of the same group; each replica refits from `fit.params`.
// `accept` may reject a replica's parameters (e.g. out of physical range).
BootstrapResult residual_bootstrap(
    const LeastSquaresProblem& problem, const LeastSquaresFit& fit, int resamples,
    std::uint64_t seed, int parameter,
    const std::function<bool(const Eigen::VectorXd&)>& accept = nullptr);

}  // namespace mm::analysis
