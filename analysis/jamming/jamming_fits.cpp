#include "analysis/jamming/jamming_fits.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "analysis/jamming/jamming_laws.hpp"
#include "analysis/jamming/least_squares.hpp"

namespace mm::analysis {

namespace {

// Points of the window with finite values in `y`.
struct WindowData {
  std::vector<double> nu, y;
};

WindowData window_points(const std::vector<double>& nu, const std::vector<double>& y, FitWindow w) {
  WindowData d;
  for (std::size_t i = 0; i < nu.size() && i < y.size(); ++i)
    if (nu[i] >= w.lo && nu[i] <= w.hi && std::isfinite(y[i])) {
      d.nu.push_back(nu[i]);
      d.y.push_back(y[i]);
    }
  return d;
}

Eigen::VectorXd as_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// The candidates phi_J for the profile search that seeds the optimiser: the start value and a
// grid from 0.03 below the window to 0.05 into it (a rounded foot puts phi_J well inside).
std::vector<double> phi_candidates(double lo, double phi_start) {
  std::vector<double> phis;
  if (std::isfinite(phi_start)) phis.push_back(phi_start);
  for (int k = 0; k <= 160; ++k) phis.push_back(lo - 0.03 + 0.0005 * k);
  return phis;
}

// Linear least squares of y on the columns of `a`; returns the sum of squared residuals.
double linear_fit(const Eigen::MatrixXd& a, const Eigen::VectorXd& y, Eigen::VectorXd& coef) {
  coef = a.colPivHouseholderQr().solve(y);
  return (a * coef - y).squaredNorm();
}

// A bounded phi_J: within 0.1 below the window and not above it.
bool plausible_phi(double phi, FitWindow w) { return phi > w.lo - 0.1 && phi < w.hi && phi > 0; }

// The optimiser's first parameter u and phi_J. Unbounded: u = phi_J. Bounded below the window's
// first point nu_1 (the coordination law holds only above jamming, so every point it fits must
// lie above phi_J): phi_J = nu_1 - exp(u).
struct PhiMap {
  bool bounded = false;
  double edge = 0.0;
  double phi(double u) const { return bounded ? edge - std::exp(u) : u; }
  double dphi_du(double u) const { return bounded ? -std::exp(u) : 1.0; }
  double u(double phi) const { return bounded ? std::log(edge - phi) : phi; }
};

// Fills `e` from the fit; returns true when a bounded phi_J ran to the window's first point (the
// optimum is on the bound, where the covariance means nothing: the caller drops that point).
bool fill_common(JammingEstimate& e, const LeastSquaresProblem& problem, const LeastSquaresFit& fit,
                 const std::vector<const char*>& names, FitWindow window, int bootstrap,
                 std::uint64_t seed, const PhiMap& map,
                 const std::function<bool(const Eigen::VectorXd&)>& accept) {
  e.window = window;
  e.points = static_cast<int>(problem.y.size());
  e.message = fit.message;
  if (map.bounded && fit.params.allFinite() && map.edge - map.phi(fit.params[0]) < 1e-7) {
    e.message = fmt::format("phi_J runs to the window's first point {:.5f}", map.edge);
    return true;
  }
  if (!fit.ok) {
    // Where the optimiser gave up, to see which way the law fails (not when it never ran).
    if (fit.evaluations > 0 && fit.params.allFinite()) {
      e.message += " (last at";
      for (std::size_t j = 0; j < names.size(); ++j) {
        const double v = fit.params[static_cast<Eigen::Index>(j)];
        e.message += fmt::format("{} {} = {:.4g}", j ? "," : "", names[j], j == 0 ? map.phi(v) : v);
      }
      e.message += ")";
    }
    return false;
  }
  if (!accept(fit.params)) {
    e.message = fmt::format("the optimum is out of range (phi_J = {:.4f} for window {:.4f}-{:.4f})",
                            map.phi(fit.params[0]), window.lo, window.hi);
    return false;
  }
  // Covariance of (phi_J, others) from that of (u, others): the delta method, T C T^T.
  Eigen::MatrixXd to_phi = Eigen::MatrixXd::Identity(fit.params.size(), fit.params.size());
  to_phi(0, 0) = map.dphi_du(fit.params[0]);
  const Eigen::MatrixXd covariance = to_phi * fit.covariance * to_phi.transpose();
  e.ok = true;
  e.phi_j = map.phi(fit.params[0]);
  e.sigma = std::sqrt(covariance(0, 0));
  e.residual_rms = std::sqrt(fit.chi2 / static_cast<double>(problem.y.size()));
  for (std::size_t j = 0; j < names.size(); ++j) {
    const auto k = static_cast<Eigen::Index>(j);
    e.parameters.push_back({names[j], j == 0 ? e.phi_j : fit.params[k], std::sqrt(covariance(k, k))});
  }
  BootstrapResult boot = residual_bootstrap(problem, fit, bootstrap, seed, 0, accept);
  for (double& v : boot.values) v = map.phi(v);
  std::sort(boot.values.begin(), boot.values.end());
  e.bootstrap_requested = boot.requested;
  e.bootstrap_succeeded = boot.succeeded;
  if (boot.succeeded >= 2) {
    e.bootstrap_sigma = boot.standard_deviation();
    e.interval68 = {boot.quantile(0.16), boot.quantile(0.84)};
    e.interval95 = {boot.quantile(0.025), boot.quantile(0.975)};
  }
  return false;
}

// Fits with `once` (which reports whether phi_J ran to the first point of the window); when it
// did, that point is taken to be at or below jamming and the window starts after it (up to
// `tries` times). The message says how many points were dropped.
JammingEstimate fit_above_first_point(
    FitWindow window, const std::vector<double>& nu, int tries,
    const std::function<JammingEstimate(FitWindow, bool&)>& once) {
  JammingEstimate e;
  for (int dropped = 0; dropped <= tries; ++dropped) {
    bool at_edge = false;
    e = once(window, at_edge);
    if (!at_edge) {
      if (dropped > 0)
        e.message += fmt::format("; dropped the {} lowest point(s) of the window, where phi_J ran "
                                 "to the first point", dropped);
      return e;
    }
    const auto next = std::upper_bound(nu.begin(), nu.end(), window.lo);
    if (next == nu.end()) break;
    window.lo = std::nextafter(*next, 2.0);
  }
  e.message += fmt::format(" (still after dropping {} points)", tries);
  return e;
}

// Seeds for the pressure law (phi_J, p0, gamma_p) by profiling phi_J with p0, gamma_p linear.
Eigen::VectorXd pressure_start(const WindowData& d, double lo, double phi_start) {
  Eigen::VectorXd best;
  double best_rss = INFINITY;
  const auto n = static_cast<Eigen::Index>(d.nu.size());
  for (double phi : phi_candidates(lo, phi_start)) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, 2);
    int above = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double x = d.nu[static_cast<std::size_t>(i)] / phi - 1.0;
      if (x <= 0) continue;
      a(i, 0) = x;
      a(i, 1) = x * x;
      ++above;
    }
    if (above < 3) continue;
    Eigen::VectorXd coef;
    const double rss = linear_fit(a, as_vector(d.y), coef);
    if (!(coef[0] > 0) || !(rss < best_rss)) continue;
    best_rss = rss;
    best = Eigen::Vector3d(phi, coef[0], -coef[1] / coef[0]);
  }
  return best;
}

// Seeds for the coordination law (phi_J, C0, C1, beta): profile phi_J and beta, C0 and C1 linear.
Eigen::VectorXd coordination_start(const WindowData& d, double lo, double phi_start) {
  Eigen::VectorXd best;
  if (d.nu.size() < 4) return best;  // 4 parameters; and an empty window has no first point
  double best_rss = INFINITY;
  const auto n = static_cast<Eigen::Index>(d.nu.size());
  for (double phi : phi_candidates(lo, phi_start))
    for (double beta = 0.25; beta <= 1.5001; beta += 0.05) {
      if (!(phi < d.nu.front())) continue;  // the law holds only above jamming
      Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, 2);
      int above = 0;
      for (Eigen::Index i = 0; i < n; ++i) {
        const double x = d.nu[static_cast<std::size_t>(i)] / phi - 1.0;
        a(i, 0) = 1.0;
        if (x <= 0) continue;
        a(i, 1) = std::pow(x, beta);
        ++above;
      }
      if (above < 4) continue;
      Eigen::VectorXd coef;
      const double rss = linear_fit(a, as_vector(d.y), coef);
      if (!(rss < best_rss)) continue;
      best_rss = rss;
      best = Eigen::Vector4d(phi, coef[0], coef[1], beta);
    }
  return best;
}

// Writes the law at every nu into f[row0 + i] and its gradient into the Jacobian columns
// `columns` (the law's parameters' places in the fit's parameter vector).
template <class Law>
void evaluate_law(const std::vector<double>& nu, const double* law_params, const int* columns,
                  Eigen::Index row0, Eigen::VectorXd& f, Eigen::MatrixXd* jac) {
  for (std::size_t i = 0; i < nu.size(); ++i) {
    const Eigen::Index r = row0 + static_cast<Eigen::Index>(i);
    f[r] = Law::value(nu[i], law_params);
    if (!jac) continue;
    const auto g = Law::gradient(nu[i], law_params);
    for (int j = 0; j < Law::n_params; ++j) (*jac)(r, columns[j]) = g[static_cast<std::size_t>(j)];
  }
}

constexpr int kIdentityColumns[4] = {0, 1, 2, 3};

}  // namespace

JammingEstimate fit_pressure_law(const JammingCurve& curve, FitWindow window, double phi_start,
                                 int bootstrap, std::uint64_t seed) {
  JammingEstimate e;
  e.name = "pressure";
  e.label = "pressure fit";
  e.window = window;
  const WindowData d = window_points(curve.nu, curve.p, window);
  e.points = static_cast<int>(d.nu.size());
  const Eigen::VectorXd start = pressure_start(d, window.lo, phi_start);
  if (start.size() == 0) {
    e.message = fmt::format("no positive pressure law fits the {} points of the window", e.points);
    return e;
  }
  LeastSquaresProblem problem;
  problem.y = as_vector(d.y);
  problem.weight = Eigen::VectorXd::Ones(problem.y.size());
  problem.model = [&d](const Eigen::VectorXd& p, Eigen::VectorXd& f, Eigen::MatrixXd* jac) {
    f.resize(static_cast<Eigen::Index>(d.nu.size()));
    if (jac) jac->setZero(static_cast<Eigen::Index>(d.nu.size()), 3);
    evaluate_law<PressureLaw>(d.nu, p.data(), kIdentityColumns, 0, f, jac);
  };
  const LeastSquaresFit fit = least_squares(problem, start);
  const auto accept = [window](const Eigen::VectorXd& p) {
    return plausible_phi(p[0], window) && p[1] > 0;
  };
  fill_common(e, problem, fit, {"phi_J", "p0", "gamma_p"}, window, bootstrap, seed, PhiMap{},
              accept);
  return e;
}

namespace {

// The coordination law on the window's points in the parameters (u, C0, C1, beta), phi_J = map.phi(u);
// with a finite `fixed_beta`, in (u, C0, C1) with beta held at that value.
decltype(LeastSquaresProblem::model) coordination_model(const WindowData& d, PhiMap map,
                                                       double fixed_beta) {
  return [&d, map, fixed_beta](const Eigen::VectorXd& p, Eigen::VectorXd& f, Eigen::MatrixXd* jac) {
    const auto rows = static_cast<Eigen::Index>(d.nu.size());
    const bool free_beta = std::isnan(fixed_beta);
    f.resize(rows);
    const double law[4] = {map.phi(p[0]), p[1], p[2], free_beta ? p[3] : fixed_beta};
    // The law's gradient has 4 entries; with beta held, its column is computed and dropped.
    Eigen::MatrixXd held;
    Eigen::MatrixXd* target = free_beta ? jac : (jac ? &held : nullptr);
    if (target) target->setZero(rows, 4);
    evaluate_law<CoordinationLaw>(d.nu, law, kIdentityColumns, 0, f, target);
    if (!jac) return;
    if (!free_beta) *jac = held.leftCols(3);
    jac->col(0) *= map.dphi_du(p[0]);
  };
}

JammingEstimate fit_coordination_once(const JammingCurve& curve, FitWindow window,
                                      double phi_start, int bootstrap, std::uint64_t seed,
                                      bool& at_edge) {
  JammingEstimate e;
  e.name = "coordination";
  e.label = "coordination fit";
  e.window = window;
  const WindowData d = window_points(curve.nu, curve.c, window);
  e.points = static_cast<int>(d.nu.size());
  const Eigen::VectorXd start = coordination_start(d, window.lo, phi_start);
  if (start.size() == 0) {
    e.message = e.points < 4 ? fmt::format("the window {:.4g}-{:.4g} holds {} point(s) with a finite "
                                           "coordination: too few for the law's 4 parameters",
                                           window.lo, window.hi, e.points)
                             : fmt::format("the {} points of the window are too few", e.points);
    return e;
  }
  const PhiMap map{true, d.nu.front()};
  LeastSquaresProblem problem;
  problem.y = as_vector(d.y);
  problem.weight = Eigen::VectorXd::Ones(problem.y.size());
  problem.model = coordination_model(d, map, kNaN);
  Eigen::VectorXd u_start = start;
  u_start[0] = map.u(start[0]);
  const LeastSquaresFit fit = least_squares(problem, u_start);
  const auto accept = [window, map](const Eigen::VectorXd& p) {
    return plausible_phi(map.phi(p[0]), window) && p[3] > 0 && p[3] < 5;
  };
  at_edge = fill_common(e, problem, fit, {"phi_J", "C0", "C1", "beta"}, window, bootstrap, seed,
                        map, accept);
  if (e.ok || at_edge) return e;
  // The free exponent can run away (beta -> 0 with C0 -> -inf, C1 -> +inf: a logarithm fits a
  // rate-rounded curve better than any power). Then fit with beta fixed at 1/2, the square-root
  // law of frictionless jamming (O'Hern et al. 2003; Goncu et al. 2010 find beta near 0.5), and say so.
  const std::string free_failure = e.message;
  constexpr double kBeta = 0.5;
  LeastSquaresProblem fixed = problem;
  fixed.model = coordination_model(d, map, kBeta);
  const LeastSquaresFit fixed_fit = least_squares(fixed, u_start.head(3));
  const auto accept_fixed = [window, map](const Eigen::VectorXd& p) {
    return plausible_phi(map.phi(p[0]), window);
  };
  JammingEstimate f = e;
  f.parameters.clear();
  at_edge = fill_common(f, fixed, fixed_fit, {"phi_J", "C0", "C1"}, window, bootstrap, seed, map,
                        accept_fixed);
  if (!f.ok) return e;  // report the free fit's failure
  f.parameters.push_back({"beta", kBeta, 0.0});  // fixed: no uncertainty
  f.message += fmt::format("; beta fixed at {} (the free-exponent fit failed: {})", kBeta, free_failure);
  return f;
}

JammingEstimate fit_joint_once(const JammingCurve& curve, FitWindow window,
                               const JammingEstimate& pressure, const JammingEstimate& coordination,
                               int bootstrap, std::uint64_t seed, bool& at_edge) {
  JammingEstimate e;
  e.name = "joint";
  e.label = "joint fit";
  e.window = window;
  if (!pressure.ok || !coordination.ok) {
    e.message = "needs the pressure and the coordination fits to succeed (their residuals weigh "
                "the two curves)";
    return e;
  }
  const WindowData dp = window_points(curve.nu, curve.p, window);
  const WindowData dc = window_points(curve.nu, curve.c, window);
  const auto np = static_cast<Eigen::Index>(dp.nu.size()), nc = static_cast<Eigen::Index>(dc.nu.size());
  LeastSquaresProblem problem;
  problem.y.resize(np + nc);
  problem.y << as_vector(dp.y), as_vector(dc.y);
  problem.weight.resize(np + nc);
  problem.weight << Eigen::VectorXd::Constant(np, 1.0 / pressure.residual_rms),
      Eigen::VectorXd::Constant(nc, 1.0 / coordination.residual_rms);
  problem.group.assign(static_cast<std::size_t>(np), 0);
  problem.group.insert(problem.group.end(), static_cast<std::size_t>(nc), 1);
  if (nc == 0) {
    e.message = "no coordination points in the window";
    return e;
  }
  const PhiMap map{true, dc.nu.front()};  // shared phi_J: below every coordination point
  problem.model = [&dp, &dc, np, nc, map](const Eigen::VectorXd& p, Eigen::VectorXd& f,
                                          Eigen::MatrixXd* jac) {
    f.resize(np + nc);
    if (jac) jac->setZero(np + nc, 6);
    static constexpr int kPressureColumns[3] = {0, 1, 2};
    static constexpr int kCoordinationColumns[4] = {0, 3, 4, 5};
    const double phi = map.phi(p[0]);
    const double pp[3] = {phi, p[1], p[2]};
    const double pc[4] = {phi, p[3], p[4], p[5]};
    evaluate_law<PressureLaw>(dp.nu, pp, kPressureColumns, 0, f, jac);
    evaluate_law<CoordinationLaw>(dc.nu, pc, kCoordinationColumns, np, f, jac);
    if (jac) jac->col(0) *= map.dphi_du(p[0]);
  };
  const auto& a = pressure.parameters;
  const auto& b = coordination.parameters;
  // Start from the pressure fit's phi_J unless it lies above the first coordination point.
  const double phi0 = a[0].value < map.edge ? a[0].value : b[0].value;
  Eigen::VectorXd start(6);
  start << map.u(phi0), a[1].value, a[2].value, b[1].value, b[2].value, b[3].value;
  const LeastSquaresFit fit = least_squares(problem, start);
  const auto accept = [window, map](const Eigen::VectorXd& p) {
    return plausible_phi(map.phi(p[0]), window) && p[1] > 0 && p[5] > 0 && p[5] < 5;
  };
  at_edge = fill_common(e, problem, fit, {"phi_J", "p0", "gamma_p", "C0", "C1", "beta"}, window,
                        bootstrap, seed, map, accept);
  // The usual reason: the two curves want different phi_J (fast compressions), and the pressure
  // law, held at a compromise, degenerates (p0 -> 0, gamma_p -> -inf, only their product fixed).
  const double gap = std::abs(a[0].value - b[0].value);
  const double spread = std::hypot(a[0].sigma, b[0].sigma);
  if (!e.ok && std::isfinite(spread) && gap > 3.0 * spread)
    e.message += fmt::format("; the pressure and coordination fits disagree on phi_J ({:.4f} and {:.4f}, "
                             "{:.1f} standard errors apart): no single phi_J serves both curves here",
                             a[0].value, b[0].value, gap / spread);
  return e;
}

}  // namespace

JammingEstimate fit_coordination_law(const JammingCurve& curve, FitWindow window,
                                     double phi_start, int bootstrap, std::uint64_t seed) {
  return fit_above_first_point(window, curve.nu, 3, [&](FitWindow w, bool& at_edge) {
    return fit_coordination_once(curve, w, phi_start, bootstrap, seed, at_edge);
  });
}

JammingEstimate fit_joint_laws(const JammingCurve& curve, FitWindow window,
                               const JammingEstimate& pressure, const JammingEstimate& coordination,
                               int bootstrap, std::uint64_t seed) {
  return fit_above_first_point(window, curve.nu, 3, [&](FitWindow w, bool& at_edge) {
    return fit_joint_once(curve, w, pressure, coordination, bootstrap, seed, at_edge);
  });
}

void add_window_variants(JammingEstimate& e, double onset, const FitOptions& options,
                         bool below_onset, const std::function<JammingEstimate(FitWindow)>& refit) {
  double lo = kNaN, hi = kNaN;
  for (double offset : options.lo_offsets)
    for (double width : options.widths) {
      if (offset < 0 && !below_onset) continue;
      const FitWindow w{onset + offset, onset + offset + width};
      const JammingEstimate v = refit(w);
      e.window_variants.push_back({w, v.points, v.ok, v.phi_j, v.sigma, v.ok ? "" : v.message});
      if (!v.ok) continue;
      lo = std::isnan(lo) ? v.phi_j : std::min(lo, v.phi_j);
      hi = std::isnan(hi) ? v.phi_j : std::max(hi, v.phi_j);
    }
  e.window_spread = 0.5 * (hi - lo);
}

}  // namespace mm::analysis
