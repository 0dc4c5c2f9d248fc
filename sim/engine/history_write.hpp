#pragma once
// After pass 3 of the batched force loop (contact_batch.hpp): the block's contact history goes
// back to the list. A touching entry takes its contact's new delta_max, spring and Coulomb state;
// an entry out of contact is cleared. Two implementations that leave the list the same bit for
// bit: a portable one, entry by entry, and one with
// AVX-512 that writes 8 entries per store, expanding the contacts' values into the touching lanes
// of each group (b.touching, from pass 1) and zeros into the others.

#include <cstddef>
#include <cstdint>

#include "sim/engine/contact_batch.hpp"
#include "sim/engine/cpu_avx512.hpp"
#include "sim/engine/neighbor_list.hpp"

namespace mm::sim {

// The block of entries [e, e_end), its contacts in order and b.touching as pass 1 left them.
template <bool Friction, bool Plastic>
void write_history_portable(std::uint32_t e, std::uint32_t e_end, const ContactBatch& b, NeighborList& list);
template <bool Friction, bool Plastic>
void write_history_avx512(std::uint32_t e, std::uint32_t e_end, const ContactBatch& b, NeighborList& list);
inline bool cpu_has_avx512_history_write() { return cpu_avx512().f && cpu_avx512().vl && cpu_avx512().bw; }

}  // namespace mm::sim
