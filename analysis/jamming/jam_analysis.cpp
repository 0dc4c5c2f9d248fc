#include "analysis/jamming/jam_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numeric>
#include <utility>
#include <stdexcept>

#include "analysis/jamming/fit_report.hpp"
#include "analysis/jamming/jamming_fits.hpp"
#include "analysis/jamming/pressure_onset.hpp"

namespace mm::analysis {

namespace {

bool wants(const std::string& method, const char* name) { return method == "all" || method == name; }

JammingEstimate failed(const char* name, const char* label, std::string message) {
  JammingEstimate e;
  e.name = name;
  e.label = label;
  e.message = std::move(message);
  return e;
}

// The default window's start. It begins at the onset; where the pressure law does not fit there
// (a rounded foot below jamming, from a finite strain rate or kinetic pressure, is not the law;
// fast frictionless compressions carry a collisional foot 0.1 wide), the start steps up by 0.005
// while a whole window still fits in the data; then it moves up to the pressure fit's phi_J
// while that lies inside the window, until start and phi_J agree (self-consistent: the laws hold
// above phi_J). Returns the start and the number of moves.
std::pair<double, int> window_anchor(const JammingCurve& curve, double onset, const FitOptions& fit) {
  const auto pressure_at = [&](double lo) {
    return fit_pressure_law(curve, {lo, lo + fit.window_width}, lo, 0, fit.seed);
  };
  double lo = onset;
  int moves = 0;
  JammingEstimate p = pressure_at(lo);
  const double last_start = curve.nu.back() - 0.5 * fit.window_width;
  while (!p.ok && lo + 0.005 <= last_start) {
    p = pressure_at(lo += 0.005);
    ++moves;
  }
  if (!p.ok) return {onset, 0};
  for (int k = 0; k < 10 && p.ok && p.phi_j > lo + 1e-4; ++k, ++moves) p = pressure_at(lo = p.phi_j);
  return {lo, moves};
}

}  // namespace

JammingCurve branch_curve(const CsvTable& table, const JamOptions& o, JamReport& report) {
  const auto& nu = table.numbers(o.phi_column);
  const auto& p = table.numbers(o.p_column);
  const bool need_c = o.method == "coordination" || o.method == "joint";
  const std::vector<double>* c = nullptr;
  if (table.has(o.c_column) || need_c) c = &table.numbers(o.c_column);
  // Rows with a non-finite nu are left out before the split: in the d(nu) split one would also
  // drop the row after it and cut a segment in two, of which only the wider would be kept.
  std::vector<std::size_t> finite_nu;
  for (std::size_t r = 0; r < nu.size(); ++r)
    if (std::isfinite(nu[r])) finite_nu.push_back(r);
  const BranchSplit split = split_branches(table, finite_nu, o.phi_column, o.kind_column);
  report.split_method = split.method;
  const std::vector<std::size_t>& positions = split.rows(o.branch);  // in finite_nu
  const auto table_rows = [&finite_nu](const std::vector<std::size_t>& at) {
    std::vector<std::size_t> out;
    for (std::size_t k : at) out.push_back(finite_nu[k]);
    return out;
  };
  std::vector<std::size_t> rows = table_rows(positions);
  // Segments of the branch: its phases when the table numbers them, else its contiguous runs.
  std::vector<std::vector<std::size_t>> segments;
  const bool numbered = table.has(o.phase_column) && table.is_numeric(o.phase_column);
  if (numbered) {
    const auto& phase = table.numbers(o.phase_column);
    for (std::size_t r : rows) {
      if (segments.empty() || phase[segments.back().back()] != phase[r]) segments.emplace_back();
      segments.back().push_back(r);
    }
  } else {
    for (const auto& run : contiguous_runs(positions)) segments.push_back(table_rows(run));
  }
  report.segments = static_cast<int>(segments.size());
  if (o.phase) {
    const auto& phase = table.numbers(o.phase_column);
    std::erase_if(rows, [&](std::size_t r) { return phase[r] != static_cast<double>(*o.phase); });
    report.selection = fmt::format("phase {} (given)", *o.phase);
  } else if (segments.size() > 1 && !o.all_segments) {
    // A preparation phase (compression of the initial gas) or a second cycle would mix other
    // states into the curve: keep the segment spanning the widest nu range.
    const auto span = [&](const std::vector<std::size_t>& seg) {
      const auto [lo, hi] = std::minmax_element(seg.begin(), seg.end(), [&](std::size_t a, std::size_t b) {
        return nu[a] < nu[b];
      });
      return nu[*hi] - nu[*lo];
    };
    std::size_t best = 0;
    for (std::size_t k = 1; k < segments.size(); ++k)
      if (span(segments[k]) > span(segments[best])) best = k;
    rows = segments[best];
    report.selection =
        numbered ? fmt::format("phase {:g} (the widest nu range of {} phases on this branch)",
                               table.numbers(o.phase_column)[rows.front()], segments.size())
                 : fmt::format("rows {}-{} (the widest nu range of {} segments on this branch)",
                               table.line_of_row(rows.front()), table.line_of_row(rows.back()),
                               segments.size());
  } else {
    report.selection = segments.size() > 1 ? "all segments" : "the whole branch";
  }
  std::erase_if(rows, [&](std::size_t r) { return !std::isfinite(nu[r]) || !std::isfinite(p[r]); });
  std::stable_sort(rows.begin(), rows.end(), [&](std::size_t a, std::size_t b) { return nu[a] < nu[b]; });
  JammingCurve curve;
  if (!c) curve.c_missing = fmt::format("no coordination column `{}` in {}", o.c_column, o.input);
  for (std::size_t r : rows) {
    curve.nu.push_back(nu[r]);
    curve.p.push_back(p[r]);
    if (c) curve.c.push_back((*c)[r]);
  }
  report.rows = static_cast<int>(rows.size());
  if (!rows.empty()) {
    report.nu_min = curve.nu.front();
    report.nu_max = curve.nu.back();
  }
  return curve;
}

namespace {

// A phi_J below every nu of the branch is extrapolated: the data do not reach below jamming (a
// compression that starts jammed), and the fit's sigma, a few 1e-4 there, does not show it.
void refuse_below_the_data(JammingEstimate& e, const JammingCurve& curve) {
  if (!e.ok || curve.nu.empty() || !(e.phi_j < curve.nu.front())) return;
  e.ok = false;
  e.message = fmt::format("phi_J = {:.4f} lies below the branch's first point (nu = {:.4f}): the branch does not "
                          "reach below jamming, and the fit extrapolates",
                          e.phi_j, curve.nu.front());
}

std::vector<JammingEstimate> estimates_of_the_curve(const JammingCurve& curve, const std::string& method,
                                                    const OnsetOptions& onset_options, const FitOptions& fit) {
  static const char* kMethods[] = {"onset", "pressure", "coordination", "joint", "all"};
  if (std::find_if(std::begin(kMethods), std::end(kMethods),
                   [&](const char* m) { return method == m; }) == std::end(kMethods))
    throw std::invalid_argument(fmt::format(
        "method `{}`: expected onset, pressure, coordination, joint or all", method));
  std::vector<JammingEstimate> out;
  const JammingEstimate onset = pressure_onset(curve, onset_options);
  out.push_back(onset);
  if (method == "onset") return out;

  const bool user_window = std::isfinite(fit.window.lo) && std::isfinite(fit.window.hi);
  double anchor = user_window ? fit.window.lo : onset.phi_j;
  std::string note;
  // Without a quiet floor the branch starts in jamming's rise: the fits can still place phi_J
  // from its first point (or fail as extrapolating, below, when it starts jammed).
  const bool from_first_point = !user_window && onset.floor_rises && !curve.nu.empty();
  if (from_first_point) {
    anchor = curve.nu.front();
    note = "; window from the branch's first point: the onset has no quiet floor";
  }
  if (!user_window && std::isfinite(anchor)) {
    const auto [moved, moves] = window_anchor(curve, anchor, fit);
    if (moves > 0)
      note += fmt::format("; window moved up from the {} {:.4f} to {:.4f}, where the pressure "
                          "fit's phi_J and the window start agree",
                          from_first_point ? "first point" : "onset", anchor, moved);
    anchor = moved;
  }
  if (!std::isfinite(anchor)) {
    const std::string why = "no fit window: the pressure onset failed (" + onset.message +
                            "); give the window explicitly";
    if (wants(method, "pressure") || method == "joint") out.push_back(failed("pressure", "pressure fit", why));
    if (wants(method, "coordination") || method == "joint")
      out.push_back(failed("coordination", "coordination fit", why));
    if (wants(method, "joint")) out.push_back(failed("joint", "joint fit", why));
    return out;
  }
  const FitWindow window = user_window ? fit.window : FitWindow{anchor, anchor + fit.window_width};
  const double start = anchor;
  const bool have_c = !curve.c.empty();
  const int nb = fit.bootstrap;

  JammingEstimate pressure, coordination;
  if (wants(method, "pressure") || method == "joint") {
    pressure = fit_pressure_law(curve, window, start, nb, fit.seed);
    pressure.message += note;
    add_window_variants(pressure, anchor, fit, true, [&](FitWindow w) {
      return fit_pressure_law(curve, w, start, 0, fit.seed);
    });
    out.push_back(pressure);
  }
  if (wants(method, "coordination") || method == "joint") {
    if (!have_c) {
      coordination = failed("coordination", "coordination fit",
                            curve.c_missing.empty() ? "no coordination data" : curve.c_missing);
    } else {
      coordination = fit_coordination_law(curve, window, start, nb, fit.seed);
      coordination.message += note;
      add_window_variants(coordination, anchor, fit, false, [&](FitWindow w) {
        return fit_coordination_law(curve, w, start, 0, fit.seed);
      });
    }
    out.push_back(coordination);
  }
  if (wants(method, "joint")) {
    JammingEstimate joint = fit_joint_laws(curve, window, pressure, coordination, nb, fit.seed);
    joint.message += note;
    if (joint.ok)
      add_window_variants(joint, anchor, fit, false, [&](FitWindow w) {
        const JammingEstimate p = fit_pressure_law(curve, w, start, 0, fit.seed);
        const JammingEstimate c = fit_coordination_law(curve, w, start, 0, fit.seed);
        return fit_joint_laws(curve, w, p, c, 0, fit.seed);
      });
    out.push_back(joint);
  }
  return out;
}

}  // namespace

std::vector<JammingEstimate> estimate_jamming(const JammingCurve& curve, const std::string& method,
                                              const OnsetOptions& onset_options, const FitOptions& fit) {
  std::vector<JammingEstimate> out = estimates_of_the_curve(curve, method, onset_options, fit);
  for (JammingEstimate& e : out) refuse_below_the_data(e, curve);
  return out;
}

JamReport run_jam(const JamOptions& options) {
  JamReport report;
  report.options = options;
  const CsvTable table = load_curve_table(options.input, options.curves);
  if (options.p_column == "p_star" && table.has("p_star") && table.is_numeric("p_star")) {
    const auto& ps = table.numbers("p_star");
    if (!ps.empty() && std::none_of(ps.begin(), ps.end(), [](double v) { return std::isfinite(v); }))
      throw std::runtime_error(fmt::format(
          "{}: P* = P/k* needs the contact stiffness: give --k, or fit the pressure itself with --p p",
          options.input));
  }
  const JammingCurve curve = branch_curve(table, options, report);
  if (curve.nu.empty())
    throw std::runtime_error(fmt::format("{}: no rows on the {} branch (split by {})", options.input,
                                         branch_name(options.branch), report.split_method));
  report.estimates = estimate_jamming(curve, options.method, options.onset, options.fit);
  if (!options.out.empty()) write_fit_report(report, options.out);
  return report;
}

}  // namespace mm::analysis
