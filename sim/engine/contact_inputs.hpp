#pragma once
// Between passes 1 and 2 of the batched force loop (contact_batch.hpp): what the contact law
// reads of each contact's row particle i (velocity, spin) and of its list entry k (the history
// before the step), copied into the block, so that the law's stages read them in order instead
// of gathering them. The block's contacts are in list order: i and k do not decrease, and 8
// contacts in a row usually lie within 16 particles (entries) of the first, so AVX-512 reads
// them with two loads and a permute, where a gather of 8 costs ~4.7 x as much even from L1
// (docs/performance.md, thirteenth round). Two implementations that give the same block bit for bit (a copy).
//
// Where they go: v_i into tj (the normal stage turns it into v_i - v_j), omega_i into ti (the
// tangential stage turns it into the tangential velocity), delta_max and the spring before the
// step into delta_max and xi (each stage updates them in place).

#include <cstddef>
#include <cstdint>

#include "sim/engine/contact_batch.hpp"
#include "sim/engine/cpu_avx512.hpp"

namespace mm::sim {

struct ContactInputs {
  const double *vx, *vy, *vz, *wx, *wy, *wz;       // per particle (spin only with friction)
  const double *delta_max, *xi_x, *xi_y, *xi_z;  // per list entry (with history)
  std::size_t particles, entries;
};

// The first n contacts of b (n a multiple of 8: pad_to_lanes; padding lanes index particle 0
// and entry 0).
template <bool Friction, bool Plastic>
void copy_contact_inputs_portable(std::size_t n, const ContactInputs& in, ContactBatch& b);
template <bool Friction, bool Plastic>
void copy_contact_inputs_avx512(std::size_t n, const ContactInputs& in, ContactBatch& b);
inline bool cpu_has_avx512_inputs() { return cpu_avx512().f; }

}  // namespace mm::sim
