#pragma once
// The periodic cube [0, L)^3 the engine simulates, and its minimum image.

namespace mm::sim {

struct PeriodicCube {
  double length = 1.0;
  double volume() const { return length * length * length; }
};

// Minimum image of a coordinate difference of two points inside the box (|d| < L), with
// half = L/2: one comparison each way, no division on the hot path.
inline double minimum_image(double d, double L, double half) {
  if (d > half) return d - L;
  if (d < -half) return d + L;
  return d;
}

}  // namespace mm::sim
