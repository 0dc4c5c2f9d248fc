#pragma once
// Jamming density from the onset of pressure: the first nu where P* rises above the noise floor
// of the unjammed (zero-pressure) state, the floor being estimated from the lowest-nu points.
#include <vector>

#include "analysis/jamming/jamming_estimate.hpp"

namespace mm::analysis {

// median + k * 1.4826 * MAD of p[0 .. ceil(fraction * n)) (at least 5 points); p sorted by nu.
double pressure_noise_floor(const std::vector<double>& p, double fraction, double k);

// Index of the first of `consecutive` successive points with p > floor; -1 when none.
long first_above_floor(const std::vector<double>& p, double floor, int consecutive);

// The "onset" estimator: phi_J = midpoint of the last point at or below the floor and the first
// above it; sigma^2 = (spacing/sqrt(12))^2 + (half the range of the floor variants' onsets)^2
// + rise_width^2 (how far the detection lags behind the zero crossing of the rising pressure).
JammingEstimate pressure_onset(const JammingCurve& curve, const OnsetOptions& options = {});

}  // namespace mm::analysis
