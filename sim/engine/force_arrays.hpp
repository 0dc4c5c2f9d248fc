#pragma once
// Per-particle passes of the force loop over one force (or torque) component: starting it at
// the background drag, and adding the threads' private arrays into it. Vectorised (cloned for
// AVX-512 and AVX2); internal to contact_forces.cpp.

#include <cstdint>

namespace mm::sim {

// f[i] = -gamma v[i] for i in [begin, end); returns sum v[i]^2 (summed in SIMD lanes).
double start_with_drag(double* f, const double* v, double gamma, std::int64_t begin, std::int64_t end);

// f[i] = -gamma v[i] + parts[0][i] + ... + parts[count-1][i], in that order (so the result does
// not depend on which thread reduces), and parts[u][i] = 0 for the next step, for i in
// [begin, end); returns sum v[i]^2.
double reduce_thread_parts(double* f, const double* v, double gamma, double* const* parts, int count,
                           std::int64_t begin, std::int64_t end);

}  // namespace mm::sim
