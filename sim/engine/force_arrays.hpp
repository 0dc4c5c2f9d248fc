#pragma once
// The force loop's per-particle pass that starts the forces (and torques) at the background
// drag, on the packed records. Vectorised (cloned for AVX-512 and AVX2); internal to
// contact_forces.cpp.

#include <cstdint>

namespace mm::sim {

// For particles [begin, end) of the Load and Motion records (as doubles): f = -gamma v and, with
// rotation, torque = -gamma_r omega. Returns gamma sum v^2 + gamma_r sum omega^2, the power the
// drag dissipates.
double start_with_drag(double* load, const double* motion, double gamma, double gamma_r, bool rotation,
                       std::int64_t begin, std::int64_t end);

}  // namespace mm::sim
