#pragma once
// Per-particle passes of the force loop over one force (or torque) component: starting it at
// the background drag, and adding a thread's private array into it. Vectorised (cloned for
// AVX-512 and AVX2); internal to contact_forces.cpp.

#include <cstddef>
#include <cstdint>

namespace mm::sim {

// f[i] = -gamma v[i] for i in [begin, end); returns sum v[i]^2 (summed in SIMD lanes).
double start_with_drag(double* f, const double* v, double gamma, std::int64_t begin, std::int64_t end);

// f[i] += part[i] and part[i] = 0 (ready for the next step), for i in [begin, end).
void add_and_clear(double* f, double* part, std::int64_t begin, std::int64_t end);

// The largest neighbour index of rows [row_begin, row_end) of a half list, plus one (at least
// row_end): a thread working on those rows writes no particle at or beyond it.
std::uint32_t rows_reach(const std::uint32_t* start, const std::uint32_t* j, std::size_t row_begin,
                         std::size_t row_end);

}  // namespace mm::sim
