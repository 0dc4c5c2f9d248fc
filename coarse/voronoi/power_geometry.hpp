#pragma once
// Geometry of power cells from a regular (weighted Delaunay) triangulation, free of CGAL so that
// it can be tested alone. Weights are w = r^2 (power distance |y - x|^2 - r^2).

#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "coarse/snapshot.hpp"

namespace mm::coarse::power {

// Half-space boundary seen from a particle centre: points y with normal . (y - x_i) = distance.
struct RadicalPlane {
  Vec3 normal;      // unit vector from x_i towards the neighbour x_j
  double distance;  // signed distance from x_i: (d^2 + r_i^2 - r_j^2) / (2 d)
};

// Signed distance from x_i to the radical plane of (i, j) along d = x_j - x_i.
inline double radical_distance(double d, double wi, double wj) { return (d * d + wi - wj) / (2.0 * d); }

// Volume of the part of a ball of radius r beyond a plane at signed distance t from its centre.
double cap_volume(double r, double t);

// True when the two caps of a ball (radius r, centre at the origin) beyond planes a and b share
// interior points, i.e. the "ball minus caps" formula double-counts.
bool caps_intersect(double r, const RadicalPlane& a, const RadicalPlane& b);

// Per-particle sums filled by the triangulation code, one tetrahedron at a time (no edge pass:
// CGAL's edge iterator costs three times the tetrahedra loop).
struct CellSums {
  explicit CellSums(const std::vector<double>& radius);

  // A positively oriented tetrahedron of the regular triangulation, all four points in one
  // unwrapped frame; particle[k] is the particle of vertex k. Its share of the power cell of
  // vertex k is added to particle[k] if owned[k] (one copy of each particle is owned).
  void add_tetrahedron(const std::array<Vec3, 4>& p, const std::array<double, 4>& w,
                       const std::array<int, 4>& particle, const std::array<bool, 4>& owned);
  // Turns the counts into faces and caps; call once, after the last tetrahedron.
  void finish();

  std::vector<double> radius;
  std::vector<double> volume;
  std::vector<int> incident;                             // tetrahedra around the vertex
  std::vector<int> faces;                                // = 2 + incident / 2 (Euler, link = sphere)
  std::vector<double> caps;                              // summed cap volumes
  std::vector<std::vector<RadicalPlane>> cap_planes;     // planes that cut the ball
  std::vector<double> reach2;                            // max |power vertex - x_i|^2
  std::vector<char> present;                             // has a vertex (not hidden)

 private:
  struct Overlap {
    int particle;
    Vec3 d;  // x_j - x_i, the image that overlaps
  };
  std::vector<std::vector<Overlap>> overlaps_;  // each overlapping neighbour image once
};

}  // namespace mm::coarse::power
