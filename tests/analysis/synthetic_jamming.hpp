#pragma once
// Synthetic jamming curves with a KNOWN phi_J for the estimator tests: the Goncu-Duran-Luding
// laws above jamming plus seeded Gaussian noise, a zero-pressure state with small noise below.
#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "analysis/jamming/jamming_estimate.hpp"
#include "analysis/jamming/jamming_laws.hpp"

namespace mm::analysis::testing {

struct SyntheticLaw {
  double phi_j, p0, gamma_p, c0, c1, beta;
};
// Frictionless-like (phi_J about 0.65, C0 = 6) and frictional-like (phi_J about 0.57, C0 = 4).
inline constexpr SyntheticLaw kFrictionless{0.648, 0.35, -0.4, 6.0, 7.0, 0.5};
inline constexpr SyntheticLaw kFrictional{0.571, 0.25, -0.2, 4.0, 6.0, 0.6};

struct SyntheticNoise {
  double p_below = 2e-5;  // sd of P* in the zero-pressure state below jamming
  double p_above = 5e-4;  // sd of P* above jamming (absolute)
  double p_relative = 0;  // plus this fraction of P* itself
  double c = 0.02;        // sd of C*
};

// n points evenly spaced in [nu_min, nu_max].
inline JammingCurve synthetic_curve(const SyntheticLaw& law, double nu_min, double nu_max, int n,
                                    const SyntheticNoise& noise, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double pp[3] = {law.phi_j, law.p0, law.gamma_p};
  const double pc[4] = {law.phi_j, law.c0, law.c1, law.beta};
  JammingCurve curve;
  for (int i = 0; i < n; ++i) {
    const double nu = nu_min + (nu_max - nu_min) * i / (n - 1);
    const bool jammed = nu > law.phi_j;
    curve.nu.push_back(nu);
    const double p = PressureLaw::value(nu, pp);
    curve.p.push_back(p + gauss(rng) * (jammed ? noise.p_above + noise.p_relative * p : noise.p_below));
    // Below jamming C* falls off (rattlers); only the part above jamming is fitted.
    const double c = jammed ? CoordinationLaw::value(nu, pc) : law.c0 - 30.0 * (law.phi_j - nu);
    curve.c.push_back(c + gauss(rng) * noise.c);
  }
  return curve;
}

}  // namespace mm::analysis::testing
