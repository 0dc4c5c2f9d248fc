#pragma once
// Internal to the force loop (contact_forces.cpp, contact_batch.cpp): where one thread puts its
// forces and what it sums. Not part of the engine's interface.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace mm::sim {

// A force (and torque) a thread adds to a particle that a lower thread adds to first: kept, and
// added after that thread is done, in the order made (contact_forces.cpp).
struct DeferredAdd {
  std::uint32_t particle;
  double f[6];  // force, then torque (frictional laws)
};

// Where one thread accumulates forces. One thread: the forces themselves. With threads, each
// particle's contributions must arrive in the order one thread makes them (list order), so that
// any thread count gives the same sums bit for bit: thread t adds directly only to particles
// no lower thread adds to (first[i] == t) and defers the others.
struct ForceTarget {
  double *fx, *fy, *fz, *tx, *ty, *tz;
  std::uint32_t* count;  // per-particle contact counts, or null
  const std::uint16_t* first = nullptr;  // per particle, the lowest thread that adds to it
  std::uint16_t thread = 0;
  std::vector<DeferredAdd>* deferred = nullptr;

  // Thread 0 comes first everywhere: it never defers (nor does one thread).
  bool defers(std::size_t i) const { return thread != 0 && first[i] < thread; }
  template <bool Friction>
  void defer(std::size_t i, double ax, double ay, double az, double bx, double by, double bz) const {
    deferred->push_back({static_cast<std::uint32_t>(i), {ax, ay, az, Friction ? bx : 0.0, Friction ? by : 0.0,
                                                         Friction ? bz : 0.0}});
  }
};

struct ThreadSums {
  Eigen::Matrix3d virial = Eigen::Matrix3d::Zero();
  double virial_trace = 0.0, elastic_energy = 0.0, dissipation = 0.0, viscous_virial = 0.0;
  std::size_t contacts = 0;
};

}  // namespace mm::sim
