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
  double *fx, *fy, *fz, *tx, *ty, *tz;  // read by the kicks; the drift also starts them at the drag
  const double *inv_mass, *inv_inertia;
  bool rotation;
  explicit IntegratorArrays(Particles& p);
};

struct DriftStep {
  double scale;  // affine factor of the positions this step (exactly 1 without deformation)
  double dt, L;  // time step; box length after the deformation
  double gamma_b, gamma_br;  // background damping of velocities and spins
  // The last step's closing half kick is still to do (System defers it to here, where it costs
  // no pass of its own): v += (dt/2) f/m twice, as two passes would.
  bool close_kick = false;
};

// sum v^2 and sum omega^2 of a range, after its drift (the drag's dissipated power is
// gamma_b v2 + gamma_br w2).
struct DragSums {
  double v2 = 0.0, w2 = 0.0;
  // the energy the drag dissipates in the step
  double dissipated(const DriftStep& step) const { return (step.gamma_b * v2 + step.gamma_br * w2) * step.dt; }
};

// For particles [begin, end): x *= scale, then the half kick v += (dt/2) f/m (and omega; with
// close_kick two of them, the last step's closing one first), then x += v dt wrapped into
// [0, L); then f = -gamma_b v and tau = -gamma_br omega, where the next force evaluation starts
// (ForceLoopOptions::drag_started): one pass over v and f less a step.
// Returns whether any of them has moved too far for the neighbour list (check; null when the
// list is rebuilt anyway), and adds the range's v^2 and omega^2 to `drag`. Bit for bit the
// arithmetic of the scalar loop it replaced: far jumps (and NaN) take a scalar fix-up pass.
bool drift_particles(const IntegratorArrays& a, const DriftStep& step,
                     const NeighborList::DisplacementCheck* check, std::int64_t begin, std::int64_t end,
                     DragSums& drag);

// The closing half kick v += (dt/2) f/m (and omega += (dt/2) tau/I) for particles [begin, end),
// when the full-step velocities are wanted before the next drift.
void half_kick_particles(const IntegratorArrays& a, double dt, std::int64_t begin, std::int64_t end);

}  // namespace mm::sim
