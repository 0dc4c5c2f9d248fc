#include "analysis/jamming/jamming_laws.hpp"

#include <cmath>

namespace mm::analysis {

double PressureLaw::value(double nu, const double* p) {
  const double x = nu / p[0] - 1.0;
  return x > 0.0 ? p[1] * x * (1.0 - p[2] * x) : 0.0;
}

std::array<double, 3> PressureLaw::gradient(double nu, const double* p) {
  const double x = nu / p[0] - 1.0;
  if (x <= 0.0) return {0.0, 0.0, 0.0};
  const double dx_dphi = -nu / (p[0] * p[0]);
  return {p[1] * (1.0 - 2.0 * p[2] * x) * dx_dphi, x * (1.0 - p[2] * x), -p[1] * x * x};
}

double CoordinationLaw::value(double nu, const double* p) {
  const double x = nu / p[0] - 1.0;
  return x > 0.0 ? p[1] + p[2] * std::pow(x, p[3]) : p[1];
}

std::array<double, 4> CoordinationLaw::gradient(double nu, const double* p) {
  const double x = nu / p[0] - 1.0;
  if (x <= 0.0) return {0.0, 1.0, 0.0, 0.0};
  const double dx_dphi = -nu / (p[0] * p[0]);
  const double xb = std::pow(x, p[3]);
  return {p[2] * p[3] * xb / x * dx_dphi, 1.0, xb, p[2] * xb * std::log(x)};
}

}  // namespace mm::analysis
