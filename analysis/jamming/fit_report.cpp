#include "analysis/jamming/fit_report.hpp"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <stdexcept>

namespace mm::analysis {

namespace {

// Shortest text that reads back to the same double; JSON has no NaN or infinity: null.
std::string num(double v) { return std::isfinite(v) ? fmt::format("{}", v) : "null"; }

std::string str(const std::string& s) {
  std::string out = "\"";
  for (unsigned char ch : s) {
    if (ch == '"') out += "\\\"";
    else if (ch == '\\') out += "\\\\";
    else if (ch == '\n') out += "\\n";
    else if (ch < 0x20) out += fmt::format("\\u{:04x}", ch);
    else out += static_cast<char>(ch);
  }
  return out + "\"";
}

std::string pair(double a, double b) {
  if (!std::isfinite(a) || !std::isfinite(b)) return "null";
  return fmt::format("[{}, {}]", num(a), num(b));
}

std::string status(bool ok) { return ok ? "\"ok\"" : "\"failed\""; }

std::string estimator_json(const JammingEstimate& e) {
  std::string j = "    {\n";
  j += fmt::format("      \"name\": {},\n      \"label\": {},\n", str(e.name), str(e.label));
  j += fmt::format("      \"status\": {},\n      \"message\": {},\n", status(e.ok), str(e.message));
  const double spread = e.name == "onset" ? kNaN : e.window_spread;
  const double total = std::isfinite(spread) ? std::hypot(e.sigma, spread) : e.sigma;
  j += fmt::format("      \"phi_J\": {},\n      \"sigma\": {},\n      \"sigma_with_window\": {},\n",
                   num(e.phi_j), num(e.sigma), num(total));
  j += fmt::format(
      "      \"bootstrap\": {{\"requested\": {}, \"succeeded\": {}, \"sigma\": {}, "
      "\"interval68\": {}, \"interval95\": {}}},\n",
      e.bootstrap_requested, e.bootstrap_succeeded, num(e.bootstrap_sigma),
      pair(e.interval68[0], e.interval68[1]), pair(e.interval95[0], e.interval95[1]));
  j += "      \"parameters\": {";
  for (std::size_t i = 0; i < e.parameters.size(); ++i)
    j += fmt::format("{}{}: {{\"value\": {}, \"sigma\": {}}}", i ? ", " : "",
                     str(e.parameters[i].name), num(e.parameters[i].value), num(e.parameters[i].sigma));
  j += "},\n";
  j += fmt::format("      \"window\": {},\n      \"points\": {},\n      \"residual_rms\": {},\n",
                   pair(e.window.lo, e.window.hi), e.points, num(e.residual_rms));
  j += fmt::format("      \"window_spread\": {},\n      \"window_variants\": [", num(spread));
  for (std::size_t i = 0; i < e.window_variants.size(); ++i) {
    const auto& v = e.window_variants[i];
    j += fmt::format("{}\n        {{\"window\": {}, \"points\": {}, \"status\": {}, \"phi_J\": {}, "
                     "\"sigma\": {}, \"message\": {}}}",
                     i ? "," : "", pair(v.window.lo, v.window.hi), v.points, status(v.ok),
                     num(v.phi_j), num(v.sigma), str(v.message));
  }
  j += e.window_variants.empty() ? "]" : "\n      ]";
  if (e.name == "onset") {
    j += fmt::format(",\n      \"noise_floor\": {},\n      \"floor_spread\": {},\n"
                     "      \"rise_width\": {},\n      \"floor_variants\": [",
                     num(e.noise_floor), num(e.floor_spread), num(e.rise_width));
    for (std::size_t i = 0; i < e.floor_variants.size(); ++i) {
      const auto& v = e.floor_variants[i];
      j += fmt::format("{}\n        {{\"floor_fraction\": {}, \"floor_k\": {}, \"floor\": {}, "
                       "\"status\": {}, \"phi_J\": {}}}",
                       i ? "," : "", num(v.fraction), num(v.k), num(v.floor), status(v.ok),
                       num(v.onset));
    }
    j += e.floor_variants.empty() ? "]" : "\n      ]";
  }
  return j + "\n    }";
}

}  // namespace

std::string fit_report_json(const JamReport& r) {
  const JamOptions& o = r.options;
  std::string j = "{\n  \"format\": \"micromacro-jam/1\",\n";
  j += fmt::format("  \"input\": {},\n", str(o.input));
  j += fmt::format("  \"columns\": {{\"phi\": {}, \"p\": {}, \"c\": {}}},\n", str(o.phi_column),
                   str(o.p_column), str(o.c_column));
  j += fmt::format("  \"branch\": {},\n  \"branch_split\": {},\n  \"phase\": {},\n",
                   str(branch_name(o.branch)), str(r.split_method),
                   o.phase ? fmt::format("{}", *o.phase) : "null");
  j += fmt::format("  \"segments\": {},\n  \"selection\": {},\n", r.segments, str(r.selection));
  j += fmt::format("  \"rows\": {},\n  \"nu_range\": {},\n", r.rows, pair(r.nu_min, r.nu_max));
  j += fmt::format("  \"method\": {},\n", str(o.method));
  j += fmt::format("  \"bootstrap\": {{\"resamples\": {}, \"seed\": {}, \"kind\": \"residual\"}},\n",
                   o.fit.bootstrap, o.fit.seed);
  j += fmt::format("  \"onset_rule\": {{\"floor_fraction\": {}, \"floor_k\": {}, \"consecutive\": {}}},\n",
                   num(o.onset.floor_fraction), num(o.onset.floor_k), o.onset.consecutive);
  j += fmt::format("  \"window_width\": {},\n", num(o.fit.window_width));
  j += "  \"estimators\": [\n";
  for (std::size_t i = 0; i < r.estimates.size(); ++i)
    j += estimator_json(r.estimates[i]) + (i + 1 < r.estimates.size() ? ",\n" : "\n");
  return j + "  ]\n}\n";
}

void write_fit_report(const JamReport& report, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(fmt::format("{}: cannot write", path));
    out << fit_report_json(report);
    if (!out) throw std::runtime_error(fmt::format("{}: write failed", path));
  }
  std::filesystem::rename(tmp, path);
}

std::string summary_line(const JammingEstimate& e) {
  if (!e.ok) return fmt::format("{}: FAILED: {}", e.label, e.message);
  std::string line = fmt::format("phi_J = {:.4f} +- {:.4f} ({}, {} points, ", e.phi_j, e.sigma,
                                 e.label, e.points);
  if (e.name == "onset")
    return line + fmt::format("noise floor {:.3g}, floor-rule spread {:.4f}, rise width {:.4f})",
                              e.noise_floor, e.floor_spread, e.rise_width);
  line += fmt::format("window {:.4g}-{:.4g}", e.window.lo, e.window.hi);
  if (std::isfinite(e.window_spread)) line += fmt::format(", window spread {:.4f}", e.window_spread);
  if (std::isfinite(e.interval68[0]))
    line += fmt::format(", bootstrap 68% {:.4f}-{:.4f}", e.interval68[0], e.interval68[1]);
  return line + ")";
}

}  // namespace mm::analysis
