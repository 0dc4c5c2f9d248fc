#pragma once
// The force loop's per-particle pass over one force (or torque) component: starting it at the
// background drag. Vectorised (cloned for AVX-512 and AVX2); internal to contact_forces.cpp.

#include <cstdint>

namespace mm::sim {

// f[i] = -gamma v[i] for i in [begin, end); returns sum v[i]^2 (summed in SIMD lanes).
double start_with_drag(double* f, const double* v, double gamma, std::int64_t begin, std::int64_t end);

}  // namespace mm::sim
