#pragma once
// Pass 1 of the batched force loop (contact_batch.hpp): which entries of a run of the half list
// touch. Two implementations that give the same block bit for bit: a scalar loop, and one with
// AVX-512 masks that tests 8 entries per instruction and compacts the touching ones in registers.
// The force loop takes the AVX-512 one where the CPU has it (decided once, at load time).

#include <cstddef>
#include <cstdint>

#include "sim/engine/contact_batch.hpp"
#include "sim/engine/cpu_avx512.hpp"
#include "sim/engine/neighbor_list.hpp"
#include "sim/engine/particles.hpp"

namespace mm::sim {

// How far ahead (in entries) pass 1 prefetches a neighbour's position and radius (Prefetch):
// about 12 rows, ~300 ns at 1e6 particles, a few DRAM latencies. 48 against 16 on the dense
// state: 1.7-1.9 % faster at 1.25e5 and 1e6 in 4 of 4 paired medians, the same at 2.7e4; 96 no
// better (docs/performance.md, seventeenth round).
inline constexpr std::uint32_t kPrefetchAhead = 48;

// List entries [e, e_end) (row_of[k]: the row that holds entry k, nondecreasing in k as in
// every list; the AVX-512 loop relies on it): the touching entries go to
// b's contact list (i, j, branch vector, radii; with history the entry k, with friction the
// Coulomb state), and with history b.touching says which entries touch. Returns the number of
// contacts n; only the first n are defined. With Prefetch the list must have kPrefetchAhead
// entries after e_end.
template <bool Friction, bool Plastic, bool Prefetch>
std::size_t find_contacts_scalar(const std::uint32_t* row_of, std::uint32_t e, std::uint32_t e_end,
                                 const Particles& p, const NeighborList& list, double L, double half,
                                 ContactBatch& b);
template <bool Friction, bool Plastic, bool Prefetch>
std::size_t find_contacts_avx512(const std::uint32_t* row_of, std::uint32_t e, std::uint32_t e_end,
                                 const Particles& p, const NeighborList& list, double L, double half,
                                 ContactBatch& b);
inline bool cpu_has_avx512_find() { return cpu_avx512().f && cpu_avx512().vl && cpu_avx512().bw; }

}  // namespace mm::sim
