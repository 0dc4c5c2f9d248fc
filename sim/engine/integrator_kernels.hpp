#pragma once
// The integrator's per-particle loops (velocity Verlet with the box's affine deformation), written
// so that they vectorise: no branch on the common path, no early exit. System calls them on the
// whole range, or on each thread's share of it.

#include <cstdint>

#include "sim/engine/neighbor_list.hpp"
#include "sim/engine/particles.hpp"

namespace mm::sim {

struct IntegratorArrays {
  double *x, *y, *z, *vx, *vy, *vz, *wx, *wy, *wz;
  const double *fx, *fy, *fz, *tx, *ty, *tz, *inv_mass, *inv_inertia;
  bool rotation;
  explicit IntegratorArrays(Particles& p);
};

struct DriftStep {
  double scale;  // affine factor of the positions this step (exactly 1 without deformation)
  double dt, L;  // time step; box length after the deformation
};

// For particles [begin, end): x *= scale, then the half kick v += (dt/2) f/m (and omega), then
// x += v dt wrapped into [0, L). Returns whether any of them has moved too far for the neighbour
// list (check; null when the list is rebuilt anyway). Bit for bit the arithmetic of the scalar
// loop it replaced: far jumps (and NaN) take a scalar fix-up pass over the range.
bool drift_particles(const IntegratorArrays& a, const DriftStep& step,
                     const NeighborList::DisplacementCheck* check, std::int64_t begin, std::int64_t end);

// The closing half kick v += (dt/2) f/m (and omega += (dt/2) tau/I) for particles [begin, end).
void half_kick_particles(const IntegratorArrays& a, double dt, std::int64_t begin, std::int64_t end);

}  // namespace mm::sim
