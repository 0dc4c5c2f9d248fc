#pragma once
// Internal to the force loop (contact_forces.cpp, contact_batch.cpp): where one thread puts its
// forces and what it sums. Not part of the engine's interface.

#include <Eigen/Core>
#include <cstdint>

namespace mm::sim {

// Where one thread accumulates forces: its own arrays, so the half list needs no atomics.
struct ForceTarget {
  double *fx, *fy, *fz, *tx, *ty, *tz;
  std::uint32_t* count;  // per-particle contact counts, or null
};

struct ThreadSums {
  Eigen::Matrix3d virial = Eigen::Matrix3d::Zero();
  double virial_trace = 0.0, elastic_energy = 0.0, dissipation = 0.0, viscous_virial = 0.0;
  std::size_t contacts = 0;
};

}  // namespace mm::sim
