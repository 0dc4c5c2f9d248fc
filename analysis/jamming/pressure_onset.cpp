#include "analysis/jamming/pressure_onset.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace mm::analysis {

namespace {

double median(std::vector<double> v) {
  const auto mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(mid), v.end());
  const double upper = v[mid];
  if (v.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + static_cast<long>(mid)));
}

struct Onset {
  bool ok = false;
  bool floor_rises = false;  // the floor's points are not quiet (see floor_rise)
  double floor = kNaN, phi = kNaN, spacing = kNaN;
  long index = -1;  // first point above the floor
  std::string message;
};

std::size_t floor_points(std::size_t n, double fraction) {
  return std::min(n, std::max<std::size_t>(
      5, static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(n)))));
}

// Why the lowest points are not a noise floor, or "" when they are. A branch that starts at or just
// below jamming has only the pressure's rise there, and a floor set on it put the onset anywhere
// in the rise (0.69 +- 0.08 on a branch from 0.64 with phi_J = 0.648). A floor is quiet: P* does
// not climb through it by more than 1 % of the branch's range (real unjammed floors: <= 0.2 %;
// a cooling gas falls), nor by more than 5 sigma of its point-to-point noise (pure noise).
std::string floor_rise(const JammingCurve& curve, double fraction) {
  const std::vector<double>& p = curve.p;
  const std::size_t m = floor_points(p.size(), fraction);
  const std::size_t third = std::max<std::size_t>(1, m / 3);
  const double first = median(std::vector<double>(p.begin(), p.begin() + static_cast<long>(third)));
  const double last = median(std::vector<double>(p.begin() + static_cast<long>(m - third),
                                                 p.begin() + static_cast<long>(m)));
  const auto [lo, hi] = std::minmax_element(p.begin(), p.end());
  std::vector<double> steps;
  for (std::size_t i = 1; i < m; ++i) steps.push_back(std::abs(p[i] - p[i - 1]));
  // Successive differences see the noise, not the trend; sd of a difference is sqrt(2) sigma.
  const double noise = 1.4826 * median(steps) / std::sqrt(2.0);
  const double rise = last - first, range = *hi - *lo;
  if (!(rise > 0.01 * range && rise > 5 * noise)) return "";
  return fmt::format("the lowest {:g}% of the points (nu {:.4f}-{:.4f}) are not a noise floor: P* rises "
                     "through them by {:.3g}, {:.1f}% of the branch's range; the branch starts at or "
                     "just below jamming (a smaller --floor-fraction, or --window for the fits)",
                     100 * fraction, curve.nu.front(), curve.nu[m - 1], rise, 100 * rise / range);
}

// How far above the zero-pressure level the onset was detected, in nu: the detected point minus
// the nu where a straight line through it and the next points (10 in all) reaches the median of
// the quiet part. The floor and the noise above jamming delay the detection by about this much.
double rise_width(const JammingCurve& curve, long first, double quiet_level) {
  const auto i0 = static_cast<std::size_t>(first);
  const std::size_t i1 = std::min(curve.nu.size(), i0 + 10);
  if (i1 < i0 + 3) return kNaN;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(i1 - i0);
  for (std::size_t i = i0; i < i1; ++i) {
    sx += curve.nu[i];
    sy += curve.p[i];
    sxx += curve.nu[i] * curve.nu[i];
    sxy += curve.nu[i] * curve.p[i];
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  if (!(slope > 0)) return kNaN;
  const double intercept = (sy - slope * sx) / n;
  const double nu_zero = (quiet_level - intercept) / slope;
  // A line that reaches the quiet level only below the data is not a rise but a step (the points
  // after the onset flat): its "width" was any number, up to 6e10 on a step function.
  if (!(nu_zero >= curve.nu.front())) return kNaN;
  return std::max(0.0, curve.nu[i0] - nu_zero);
}

Onset find_onset(const JammingCurve& curve, double fraction, double k, int consecutive) {
  Onset o;
  o.floor = pressure_noise_floor(curve.p, fraction, k);
  o.message = floor_rise(curve, fraction);
  if (!o.message.empty()) {
    o.floor_rises = true;
    return o;
  }
  const long i = first_above_floor(curve.p, o.floor, consecutive);
  if (i < 0) {
    o.message = fmt::format("P* never rises above the noise floor {:.3g}", o.floor);
  } else if (i == 0) {
    o.message = "P* is above the noise floor from the first point: the branch does not reach "
                "below jamming";
  } else {
    const auto u = static_cast<std::size_t>(i);
    o.ok = true;
    o.phi = 0.5 * (curve.nu[u - 1] + curve.nu[u]);
    o.spacing = curve.nu[u] - curve.nu[u - 1];
    o.index = i;
  }
  return o;
}

}  // namespace

double pressure_noise_floor(const std::vector<double>& p, double fraction, double k) {
  if (p.empty()) return kNaN;
  const std::size_t n = floor_points(p.size(), fraction);
  const std::vector<double> low(p.begin(), p.begin() + static_cast<long>(n));
  const double m = median(low);
  std::vector<double> dev(low.size());
  for (std::size_t i = 0; i < low.size(); ++i) dev[i] = std::abs(low[i] - m);
  return m + k * 1.4826 * median(dev);
}

long first_above_floor(const std::vector<double>& p, double floor, int consecutive) {
  const long n = static_cast<long>(p.size());
  for (long i = 0; i < n; ++i) {
    bool run = true;
    for (long j = i; j < std::min(n, i + std::max(1, consecutive)) && run; ++j)
      run = p[static_cast<std::size_t>(j)] > floor;
    if (run) return i;
  }
  return -1;
}

JammingEstimate pressure_onset(const JammingCurve& curve, const OnsetOptions& options) {
  JammingEstimate e;
  e.name = "onset";
  e.label = "pressure onset";
  e.points = static_cast<int>(curve.nu.size());
  if (curve.nu.size() < 10) {
    e.message = fmt::format("{} points are too few to estimate a noise floor", curve.nu.size());
    return e;
  }
  e.window = {curve.nu.front(), curve.nu.back()};
  const Onset main = find_onset(curve, options.floor_fraction, options.floor_k, options.consecutive);
  e.noise_floor = main.floor;
  double lo = kNaN, hi = kNaN;
  for (double fraction : options.fraction_variants)
    for (double k : options.k_variants) {
      const Onset v = find_onset(curve, fraction, k, options.consecutive);
      e.floor_variants.push_back({fraction, k, v.floor, v.phi, v.ok});
      if (!v.ok) continue;
      lo = std::isnan(lo) ? v.phi : std::min(lo, v.phi);
      hi = std::isnan(hi) ? v.phi : std::max(hi, v.phi);
    }
  if (!main.ok) {
    e.message = main.message;
    e.floor_rises = main.floor_rises;
    return e;
  }
  e.ok = true;
  e.phi_j = main.phi;
  e.floor_spread = 0.5 * (hi - lo);
  const double s_spacing = main.spacing / std::sqrt(12.0);
  const auto quiet = static_cast<std::size_t>(main.index);
  const double level = pressure_noise_floor(
      std::vector<double>(curve.p.begin(), curve.p.begin() + static_cast<long>(quiet)), 1.0, 0.0);
  e.rise_width = rise_width(curve, main.index, level);
  const double rise = std::isfinite(e.rise_width) ? e.rise_width : 0.0;
  e.sigma = std::sqrt(s_spacing * s_spacing + e.floor_spread * e.floor_spread + rise * rise);
  e.message = fmt::format("floor = median + {:g} MAD of the lowest {:g}% of the points; {} points "
                          "in a row above it", options.floor_k, 100 * options.floor_fraction,
                          options.consecutive);
  if (!std::isfinite(e.rise_width))
    e.message += "; no rise width (the pressure does not rise along a line from the quiet level "
                 "within the data, e.g. a step): sigma is without it";
  return e;
}

}  // namespace mm::analysis
