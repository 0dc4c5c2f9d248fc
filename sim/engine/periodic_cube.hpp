#pragma once
// The periodic cube [0, L)^3 the engine simulates, and its minimum image.

namespace mm::sim {

struct PeriodicCube {
  double length = 1.0;
  double volume() const { return length * length * length; }
};

// Minimum image of a coordinate difference of two points inside the box (|d| < L), with
// half = L/2: one comparison each way, no division on the hot path. Two selects, not branches,
// so that loops over it vectorise (after d - L, for d > half, the second never applies: rounding
// is monotonic and -half is exact).
inline double minimum_image(double d, double L, double half) {
  d = d > half ? d - L : d;
  return d < -half ? d + L : d;
}

}  // namespace mm::sim
