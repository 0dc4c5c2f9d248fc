#pragma once
// The force loop of ordinary steps, in three passes over blocks of rows of the half list:
//   1. find:    every list entry's distance; the touching ones are appended to the block's
//               contact list without a branch (the old loop mispredicted here at every contact
//               that came or went), the others to a list whose history is cleared;
//   2. law:     the contact law of the block's contacts, lane by lane (SIMD, no branch: every
//               case of the law is computed and the right one selected), into per-contact arrays;
//   3. scatter: forces, torques, history and the energy sums, serially in list order.
// Same arithmetic, same order of every sum as the one-pass loop that measuring steps still use
// (force_rows in contact_forces.cpp): the two give bit-identical forces, history and sums
// (tests/sim/test_contact_batch.cpp), so how often a run measures never changes its trajectory.

#include <cstdint>
#include <vector>

#include "sim/contact/contact_params.hpp"
#include "sim/engine/force_rows.hpp"
#include "sim/engine/neighbor_list.hpp"
#include "sim/engine/particles.hpp"
#include "sim/engine/periodic_cube.hpp"

namespace mm::sim {

// One thread's per-contact scratch for a block of rows, kept between steps (no allocation in the
// loop). Sized for kBlockEntries list entries, or for the longest row if that is longer.
struct ContactBatch {
  static constexpr std::size_t kBlockEntries = 512;  // ~120 KB of scratch: stays in L2
  std::size_t capacity = 0;
  // pass 1 -> 2: the contacts of the block
  std::vector<std::uint32_t> i, j, k;
  std::vector<double> dx, dy, dz, ai, aj;    // branch vector x_i - x_j and the two radii
  std::vector<double> sliding_before;        // the Coulomb state, as 0 or 1
  // pass 2 -> 3: what the law gives each contact
  std::vector<double> fx, fy, fz;            // total force on i
  std::vector<double> ti_x, ti_y, ti_z;      // torque contributions: l_i n x f_t ...
  std::vector<double> tj_x, tj_y, tj_z;      // ... and l_j n x f_t (both subtracted)
  std::vector<double> delta, delta_max, xi_x, xi_y, xi_z, sliding;
  std::vector<double> dashpot_n, dashpot_t, viscous, slip, virial;
  // list entries of the block that are not in contact: their history is forgotten
  std::vector<std::uint32_t> gone;

  void ensure(std::size_t entries);
};

// Rows [row_begin, row_end) of the half list, as force_rows<Friction, Plastic, false, Budget>.
template <bool Friction, bool Plastic, bool Budget>
void batched_force_rows(std::size_t row_begin, std::size_t row_end, const Particles& p,
                        NeighborList& list, const PeriodicCube& box, const ContactParams& params,
                        double dt, const ForceTarget& out, ThreadSums& sums, ContactBatch& batch);

}  // namespace mm::sim
