#include "analysis/jamming/least_squares.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <random>
#include <unsupported/Eigen/NonLinearOptimization>

namespace mm::analysis {

namespace {

// The functor interface Eigen::LevenbergMarquardt expects.
struct ResidualFunctor {
  const LeastSquaresProblem& problem;
  Eigen::Index n_params;
  mutable Eigen::VectorXd f;
  mutable Eigen::MatrixXd jac;
  mutable int evaluations = 0;

  Eigen::Index inputs() const { return n_params; }
  Eigen::Index values() const { return problem.y.size(); }

  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& r) const {
    ++evaluations;
    problem.model(x, f, nullptr);
    r = problem.weight.cwiseProduct(f - problem.y);
    return r.allFinite() ? 0 : -1;  // a non-finite model stops the fit (UserAsked)
  }
  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& jr) const {
    problem.model(x, f, &jac);
    jr = problem.weight.asDiagonal() * jac;
    return jr.allFinite() ? 0 : -1;
  }
};

const char* status_text(Eigen::LevenbergMarquardtSpace::Status s) {
  using namespace Eigen::LevenbergMarquardtSpace;
  switch (s) {
    case RelativeReductionTooSmall: return "converged (relative reduction of the sum of squares)";
    case RelativeErrorTooSmall: return "converged (relative change of the parameters)";
    case RelativeErrorAndReductionTooSmall: return "converged (sum of squares and parameters)";
    case CosinusTooSmall: return "converged (residuals orthogonal to the Jacobian)";
    case FtolTooSmall: return "converged to machine precision (ftol)";
    case XtolTooSmall: return "converged to machine precision (xtol)";
    case GtolTooSmall: return "converged to machine precision (gtol)";
    case TooManyFunctionEvaluation: return "too many function evaluations";
    case ImproperInputParameters: return "improper input parameters";
    case UserAsked: return "the model became non-finite";
    default: return "unknown optimiser status";
  }
}

bool converged(Eigen::LevenbergMarquardtSpace::Status s) {
  using namespace Eigen::LevenbergMarquardtSpace;
  return s == RelativeReductionTooSmall || s == RelativeErrorTooSmall ||
         s == RelativeErrorAndReductionTooSmall || s == CosinusTooSmall || s == FtolTooSmall ||
         s == XtolTooSmall || s == GtolTooSmall;
}

}  // namespace

LeastSquaresFit least_squares(const LeastSquaresProblem& problem, const Eigen::VectorXd& start) {
  LeastSquaresFit fit;
  fit.params = start;
  const Eigen::Index n = problem.y.size(), p = start.size();
  if (n < p + kMinResidualDof) {
    fit.message = fmt::format("{} points are too few for {} parameters: a sigma from the residuals needs "
                              "at least {} (more observables rows, or a wider window)",
                              n, p, p + kMinResidualDof);
    return fit;
  }
  ResidualFunctor functor{problem, p, {}, {}, 0};
  Eigen::LevenbergMarquardt<ResidualFunctor> lm(functor);
  lm.parameters.maxfev = 2000;
  lm.parameters.ftol = 1e-12;
  lm.parameters.xtol = 1e-12;
  const auto status = lm.minimize(fit.params);
  fit.evaluations = functor.evaluations;
  fit.message = status_text(status);
  if (!converged(status) || !fit.params.allFinite()) return fit;

  Eigen::MatrixXd jac;
  problem.model(fit.params, fit.prediction, &jac);
  const Eigen::VectorXd r = problem.weight.cwiseProduct(fit.prediction - problem.y);
  const Eigen::MatrixXd jw = problem.weight.asDiagonal() * jac;
  fit.chi2 = r.squaredNorm();
  fit.dof = static_cast<int>(n - p);
  const Eigen::MatrixXd jtj = jw.transpose() * jw;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(jtj);
  if (lu.rank() < p || !jtj.allFinite()) {
    fit.message = fmt::format("J^T J is singular at the optimum (rank {} of {}): a parameter is "
                              "not determined by the data in this window", lu.rank(), p);
    return fit;
  }
  fit.covariance = lu.inverse() * (fit.chi2 / fit.dof);
  if (!fit.covariance.allFinite() || (fit.covariance.diagonal().array() < 0).any()) {
    fit.message = "the covariance at the optimum is not finite";
    return fit;
  }
  fit.ok = true;
  return fit;
}

double BootstrapResult::quantile(double q) const {
  if (values.empty()) return std::nan("");
  const double pos = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

double BootstrapResult::standard_deviation() const {
  if (values.size() < 2) return std::nan("");
  double mean = 0.0;
  for (double v : values) mean += v;
  mean /= static_cast<double>(values.size());
  double ss = 0.0;
  for (double v : values) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / static_cast<double>(values.size() - 1));
}

BootstrapResult residual_bootstrap(const LeastSquaresProblem& problem, const LeastSquaresFit& fit,
                                   int resamples, std::uint64_t seed, int parameter,
                                   const std::function<bool(const Eigen::VectorXd&)>& accept) {
  BootstrapResult result;
  result.requested = resamples;
  if (!fit.ok || resamples <= 0) return result;
  const Eigen::Index n = problem.y.size();
  const double inflate =
      std::sqrt(static_cast<double>(n) / static_cast<double>(std::max(1, fit.dof)));
  // Indices of each group, so a residual is drawn from its own curve.
  std::vector<std::vector<Eigen::Index>> members;
  std::vector<std::size_t> group_of(static_cast<std::size_t>(n), 0);
  for (Eigen::Index i = 0; i < n; ++i) {
    const int g = problem.group.empty() ? 0 : problem.group[static_cast<std::size_t>(i)];
    if (static_cast<std::size_t>(g) >= members.size()) members.resize(static_cast<std::size_t>(g) + 1);
    members[static_cast<std::size_t>(g)].push_back(i);
    group_of[static_cast<std::size_t>(i)] = static_cast<std::size_t>(g);
  }
  const Eigen::VectorXd residual = (problem.y - fit.prediction) * inflate;
  std::mt19937_64 rng(seed);
  LeastSquaresProblem replica = problem;
  for (int b = 0; b < resamples; ++b) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& pool = members[group_of[static_cast<std::size_t>(i)]];
      const auto j = pool[static_cast<std::size_t>(rng() % pool.size())];
      replica.y[i] = fit.prediction[i] + residual[j];
    }
    const LeastSquaresFit refit = least_squares(replica, fit.params);
    if (!refit.ok || (accept && !accept(refit.params))) continue;
    result.values.push_back(refit.params[parameter]);
  }
  result.succeeded = static_cast<int>(result.values.size());
  std::sort(result.values.begin(), result.values.end());
  return result;
}

}  // namespace mm::analysis
