#pragma once
// The jamming laws of Goncu, Duran & Luding (2010, C. R. Mecanique 338, 570), as functions of the
// volume fraction nu with x = nu/phi_J - 1 (the distance to jamming):
//   pressure      P*(nu) = p0 x (1 - gamma_p x)   for x > 0, and 0 below jamming (x <= 0);
//   coordination  C*(nu) = C0 + C1 x^beta          for x > 0, and C0 at and below jamming.
// Below jamming the pressure law is the zero-pressure state (max(0, .) of the law, which is
// negative there); the coordination law has no meaning below jamming, so its fit windows lie
// above phi_J and the value C0 there only keeps the model continuous for the optimiser.
// Each law gives its value and its gradient with respect to its parameters.
#include <array>

namespace mm::analysis {

struct PressureLaw {  // parameters: phi_J, p0, gamma_p
  static constexpr int n_params = 3;
  static double value(double nu, const double* p);
  static std::array<double, 3> gradient(double nu, const double* p);
};

struct CoordinationLaw {  // parameters: phi_J, C0, C1, beta
  static constexpr int n_params = 4;
  static double value(double nu, const double* p);
  static std::array<double, 4> gradient(double nu, const double* p);
};

}  // namespace mm::analysis
