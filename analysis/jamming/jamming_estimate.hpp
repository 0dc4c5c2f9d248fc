#pragma once
// The result of one estimator of the jamming density phi_J, and the options of every estimator.
// Estimators: "onset" (pressure onset above a noise floor), "pressure" (fit of the pressure law),
// "coordination" (fit of the coordination law), "joint" (both laws sharing phi_J); see
// docs/jamming-analysis.md for the formulas and defaults.
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace mm::analysis {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One branch of a macroscopic curve, sorted by nu ascending, non-finite rows dropped.
struct JammingCurve {
  std::vector<double> nu, p;  // volume fraction, dimensionless pressure P* = P/k*
  std::vector<double> c;      // coordination (C4* by default) at the same nu; may be empty
  std::string c_missing;      // why c is empty (e.g. the column is missing), for the report
};

struct FitParameter {
  std::string name;
  double value = kNaN, sigma = kNaN;  // sigma from the covariance
};

struct FitWindow {
  double lo = kNaN, hi = kNaN;  // the fit uses the points with lo <= nu <= hi
};

// A refit on another window (the window's effect on phi_J).
struct WindowVariant {
  FitWindow window;
  int points = 0;
  bool ok = false;
  double phi_j = kNaN, sigma = kNaN;
  std::string message;
};

// The onset found with another noise-floor rule (the floor rule's effect on phi_J).
struct FloorVariant {
  double fraction = kNaN, k = kNaN;  // lowest fraction of the points, and k of median + k * MAD
  double floor = kNaN, onset = kNaN;
  bool ok = false;
};

struct JammingEstimate {
  std::string name;   // onset | pressure | coordination | joint
  std::string label;  // for the terminal: "pressure onset", "pressure fit", ...
  bool ok = false;
  std::string message;  // why it failed, or notes (the optimiser's stopping reason)
  double phi_j = kNaN;
  double sigma = kNaN;  // covariance sigma (onset: spacing, floor variation, rise width)
  int bootstrap_requested = 0, bootstrap_succeeded = 0;
  double bootstrap_sigma = kNaN;
  std::array<double, 2> interval68{kNaN, kNaN}, interval95{kNaN, kNaN};  // bootstrap percentiles
  std::vector<FitParameter> parameters;
  FitWindow window;
  int points = 0;
  double residual_rms = kNaN;  // sqrt(mean squared residual); joint: of the weighted residuals
  std::vector<WindowVariant> window_variants;
  double window_spread = kNaN;  // (max - min)/2 of phi_J over the successful window variants
  // onset only
  double noise_floor = kNaN;
  double floor_spread = kNaN;  // (max - min)/2 of the onset over the floor variants
  double rise_width = kNaN;    // detection delay: onset point minus the rise's zero crossing
  bool floor_rises = false;    // failed because P* already rises through the floor's points
  std::vector<FloorVariant> floor_variants;
};

struct OnsetOptions {
  double floor_fraction = 0.15;  // the floor is estimated on this lowest-nu fraction of the points
  double floor_k = 5.0;          // floor = median + k * 1.4826 * MAD of P* there
  int consecutive = 3;           // the onset needs this many successive points above the floor
  std::vector<double> fraction_variants{0.10, 0.15, 0.25};
  std::vector<double> k_variants{3.0, 5.0, 8.0};
};

struct FitOptions {
  double window_width = 0.10;  // default window [s, s + width], s from the onset (see docs)
  FitWindow window;            // set both to override the default window
  std::vector<double> lo_offsets{-0.005, 0.0, 0.005, 0.01};  // variants: s + offset ...
  // (offsets < 0 only for the pressure fit: the coordination law has no meaning below phi_J)
  std::vector<double> widths{0.05, 0.10, 0.15};               // ... up to + width
  int bootstrap = 200;       // residual-bootstrap resamples (0: none)
  std::uint64_t seed = 1;
};

}  // namespace mm::analysis
