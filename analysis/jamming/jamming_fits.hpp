#pragma once
// Jamming density from fits of the jamming laws (analysis/jamming/jamming_laws.hpp) on a window
// of nu above jamming, with covariance sigmas, a residual bootstrap and the window's effect.
#include <cstdint>
#include <functional>

#include "analysis/jamming/jamming_estimate.hpp"

namespace mm::analysis {

// P* = p0 x (1 - gamma_p x), x = nu/phi_J - 1 (0 below phi_J), on the points in `window`.
// `phi_start` (the window start) seeds a profile search over phi_J before Levenberg-Marquardt.
JammingEstimate fit_pressure_law(const JammingCurve& curve, FitWindow window, double phi_start,
                                 int bootstrap, std::uint64_t seed);

// C* = C0 + C1 x^beta on the points in `window` (curve.c must be filled).
JammingEstimate fit_coordination_law(const JammingCurve& curve, FitWindow window,
                                     double phi_start, int bootstrap, std::uint64_t seed);

// Both laws sharing phi_J; each curve's residuals are divided by the residual RMS of its own fit
// (`pressure`, `coordination`, which must have succeeded) so that both weigh by their noise.
JammingEstimate fit_joint_laws(const JammingCurve& curve, FitWindow window,
                               const JammingEstimate& pressure, const JammingEstimate& coordination,
                               int bootstrap, std::uint64_t seed);

// Refits (`refit`, without bootstrap) on the windows [start + offset, start + offset + width]
// for every offset and width of `options`, storing them and half their phi_J range in `e`.
// Negative offsets (windows reaching below the start) only when `below_onset`: the pressure law
// is right below jamming (zero pressure), the coordination law is not.
void add_window_variants(JammingEstimate& e, double onset, const FitOptions& options,
                         bool below_onset, const std::function<JammingEstimate(FitWindow)>& refit);

}  // namespace mm::analysis
