#pragma once
// The force loop of ordinary steps, in three passes over blocks of entries of the half list:
//   1. find:    every list entry's distance; the touching ones are appended to the block's
//               contact list without a branch (the old loop mispredicted here at every contact
//               that came or went), the others to a list whose history is cleared;
//   2. law:     the contact law of the block's contacts, lane by lane (SIMD, no branch: every
//               case of the law is computed and the right one selected), into per-contact arrays;
//               with friction in three stages (normal, tangential velocity and spring, Coulomb);
//   3. scatter: forces, torques, history and the energy sums, serially in list order.
// Same arithmetic, same order of every sum as the one-pass loop that measuring steps still use
// (force_rows in contact_forces.cpp): the two give bit-identical forces, history and sums
// (tests/sim/test_contact_batch.cpp), so how often a run measures never changes its trajectory.

#include <cstddef>
#include <cstdint>

#include "sim/contact/contact_params.hpp"
#include "sim/engine/force_rows.hpp"
#include "sim/engine/neighbor_list.hpp"
#include "sim/engine/particles.hpp"
#include "sim/engine/periodic_cube.hpp"

namespace mm::sim {

// One thread's per-contact scratch for a block of kEntries list entries, kept between steps (no
// allocation in the loop). Fixed arrays in one object, not vectors: every access is then one base
// register plus a constant offset, where ~30 separate pointers spilled to the stack and were
// reloaded at each contact. 128 entries (31 KB) keep the block in L1 from pass 1 to pass 3.
// A block is a run of list entries, whatever the rows: a row may start in one block and end in
// the next (pass 3 carries the row's sums over), so no row is too long for it.
struct ContactBatch {
  static constexpr std::size_t kEntries = 128;
  // pass 1 -> 2: the contacts of the block (64-bit indices: the law then vectorises 8 contacts
  // per AVX-512 register, where 32-bit ones made it take 16 in pairs of registers that spilled)
  alignas(64) std::uint64_t i[kEntries];
  alignas(64) std::uint64_t j[kEntries];
  alignas(64) std::uint64_t k[kEntries];
  alignas(64) double dx[kEntries];  // branch vector x_i - x_j ...
  alignas(64) double dy[kEntries];
  alignas(64) double dz[kEntries];
  alignas(64) double ai[kEntries];  // ... and the two radii
  alignas(64) double aj[kEntries];
  alignas(64) double sliding_before[kEntries];  // the Coulomb state, as 0 or 1
  // pass 2 -> 3: what the law gives each contact
  alignas(64) double fx[kEntries];  // total force on i
  alignas(64) double fy[kEntries];
  alignas(64) double fz[kEntries];
  alignas(64) double ti_x[kEntries];  // torque contributions: l_i n x f_t ...
  alignas(64) double ti_y[kEntries];
  alignas(64) double ti_z[kEntries];
  alignas(64) double tj_x[kEntries];  // ... and l_j n x f_t (both subtracted)
  alignas(64) double tj_y[kEntries];
  alignas(64) double tj_z[kEntries];
  alignas(64) double delta[kEntries];
  alignas(64) double delta_max[kEntries];
  alignas(64) double xi_x[kEntries];
  alignas(64) double xi_y[kEntries];
  alignas(64) double xi_z[kEntries];
  alignas(64) double sliding[kEntries];
  alignas(64) double f_normal[kEntries];  // between the law's stages (contact_batch.cpp)
  alignas(64) double dashpot_n[kEntries];
  alignas(64) double dashpot_t[kEntries];
  alignas(64) double viscous[kEntries];
  alignas(64) double slip[kEntries];
  alignas(64) double virial[kEntries];
  // with history: bit q of touching[g] says whether the block's entry 8 g + q touches (pass 1);
  // the entries that do not are cleared when the history goes back to the list
  alignas(64) std::uint8_t touching[kEntries / 8];
};

// From this many particles pass 1 prefetches what the force loop reads and writes of each
// neighbour (its position and radius some entries ahead; its velocities and force, and with
// friction spin and torque, for passes 2 and 3): in large systems they come from memory, not
// from cache. Below, the neighbours are in this core's last-level cache (~32 MB here, ~450 B of
// hot data per particle), the out-of-order core hides those hits by itself, and the prefetches'
// instructions cost more than they hide. Measured on dense states (docs/performance.md,
// eighteenth round), steps per second without them: 2.7e4 11-16 % more, 6.4e4 9-14 %, 1.25e5
// 1-7 %; 2.16e5 2-12 % fewer, 5.12e5 14-19 %, 1e6 22 %. It was 2e4 from the seventh round.
inline constexpr std::size_t kPrefetchParticles = 150000;

// Rows [row_begin, row_end) of the half list, as force_rows<Friction, Plastic, false, Budget>.
// prefetch: pass 1 prefetches the neighbours' state (kPrefetchParticles).
template <bool Friction, bool Plastic, bool Budget>
void batched_force_rows(std::size_t row_begin, std::size_t row_end, const Particles& p,
                        NeighborList& list, const PeriodicCube& box, const ContactParams& params,
                        double dt, bool prefetch, const std::uint32_t* row_of, const ForceTarget& out,
                        ThreadSums& sums, ContactBatch& batch);

}  // namespace mm::sim
