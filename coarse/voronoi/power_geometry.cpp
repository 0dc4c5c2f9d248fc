#include "coarse/voronoi/power_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace mm::coarse::power {

double cap_volume(double r, double t) {
  const double h = std::clamp(r - t, 0.0, 2.0 * r);
  return std::numbers::pi * h * h * (3.0 * r - h) / 3.0;
}

bool caps_intersect(double r, const RadicalPlane& a, const RadicalPlane& b) {
  // Closest point to the centre of the wedge {n_a.y >= t_a} & {n_b.y >= t_b}: the centre itself,
  // a projection on one plane that satisfies the other, or the nearest point of their common line.
  if (a.distance <= 0.0 && b.distance <= 0.0) return r > 0.0;
  const Vec3 ya = std::max(a.distance, 0.0) * a.normal;
  if (b.normal.dot(ya) >= b.distance) return ya.norm() < r;
  const Vec3 yb = std::max(b.distance, 0.0) * b.normal;
  if (a.normal.dot(yb) >= a.distance) return yb.norm() < r;
  const double c = a.normal.dot(b.normal);
  const double den = 1.0 - c * c;
  if (den < 1e-14) return false;  // parallel planes: the cases above were exhaustive
  const double alpha = (a.distance - c * b.distance) / den;
  const double beta = (b.distance - c * a.distance) / den;
  return alpha * a.distance + beta * b.distance < r * r;
}

CellSums::CellSums(const std::vector<double>& r)
    : radius(r), volume(r.size(), 0.0), incident(r.size(), 0), faces(r.size(), 0), caps(r.size(), 0.0),
      cap_planes(r.size()), reach2(r.size(), 0.0), present(r.size(), 0), overlaps_(r.size()) {}

namespace {

// Power centre of the tetrahedron (q0 = origin, q1, q2, q3): equal power distance to all four.
Vec3 tetrahedron_power_centre(const std::array<Vec3, 4>& q, const std::array<double, 4>& w) {
  const double b1 = q[1].squaredNorm() - (w[1] - w[0]);
  const double b2 = q[2].squaredNorm() - (w[2] - w[0]);
  const double b3 = q[3].squaredNorm() - (w[3] - w[0]);
  const Vec3 c23 = q[2].cross(q[3]), c31 = q[3].cross(q[1]), c12 = q[1].cross(q[2]);
  return (b1 * c23 + b2 * c31 + b3 * c12) / (2.0 * q[1].dot(c23));
}

// Power centre of the triangle (a, b, c) within its plane.
Vec3 triangle_power_centre(const Vec3& a, double wa, const Vec3& b, double wb, const Vec3& c,
                           double wc) {
  const Vec3 q1 = b - a, q2 = c - a;
  const Vec3 n = q1.cross(q2);
  const double b1 = q1.squaredNorm() - (wb - wa), b2 = q2.squaredNorm() - (wc - wa);
  return a + (b1 * q2.cross(n) + b2 * n.cross(q1)) / (2.0 * n.squaredNorm());
}

// The six edges (i, j) of a positively oriented tetrahedron with the other two vertices ordered
// so that (i, j, in, out) is an even permutation: turning about i->j counter-clockwise, the
// tetrahedron lies between its face (i, j, in) and its face (i, j, out).
// The same edge is seen from every tetrahedron around it, in frames that may differ by a period:
// keep one entry per (particle, image), images being told apart by their separation vector.
template <class Overlap>
void note_overlap(std::vector<Overlap>& list, int particle, const Vec3& d) {
  for (const Overlap& o : list)
    if (o.particle == particle && (o.d - d).squaredNorm() <= 1e-18 * d.squaredNorm()) return;
  list.push_back({particle, d});
}

constexpr int kEdges[6][4] = {{0, 1, 2, 3}, {0, 2, 3, 1}, {0, 3, 1, 2},
                              {1, 2, 0, 3}, {1, 3, 2, 0}, {2, 3, 0, 1}};

}  // namespace

void CellSums::add_tetrahedron(const std::array<Vec3, 4>& p, const std::array<double, 4>& w,
                               const std::array<int, 4>& particle, const std::array<bool, 4>& owned) {
  if (!owned[0] && !owned[1] && !owned[2] && !owned[3]) return;  // images-only tetrahedron
  std::array<int, 4> owner;
  for (int k = 0; k < 4; ++k) owner[k] = owned[k] ? particle[k] : -1;
  // Work relative to p[0]: the formulas subtract nearby points.
  const std::array<Vec3, 4> q{Vec3::Zero(), p[1] - p[0], p[2] - p[0], p[3] - p[0]};
  const Vec3 centre = tetrahedron_power_centre(q, w);
  std::array<Vec3, 4> face_centre;  // indexed by the vertex opposite the face
  for (int m = 0; m < 4; ++m) {
    const int a = (m + 1) % 4, b = (m + 2) % 4, c = (m + 3) % 4;
    face_centre[m] = triangle_power_centre(q[a], w[a], q[b], w[b], q[c], w[c]);
  }
  for (int k = 0; k < 4; ++k)
    if (owner[k] >= 0) {
      reach2[owner[k]] = std::max(reach2[owner[k]], (centre - q[k]).squaredNorm());
      present[owner[k]] = 1;
      ++incident[owner[k]];
    }
  // The face of the cells of i and j dual to edge (i, j) is the polygon of the power centres of
  // the tetrahedra around the edge; this tetrahedron adds the two triangles (M, F_in, centre) and
  // (M, centre, F_out), M being where the edge crosses the radical plane. The cone of that area
  // over x_i (height = radical distance) is i's share, the rest of the edge length is j's.
  for (const auto& e : kEdges) {
    const int i = e[0], j = e[1], in = e[2], out = e[3];
    if (owner[i] < 0 && owner[j] < 0) continue;
    const Vec3 d = q[j] - q[i];
    const double length = d.norm();
    const Vec3 n = d / length;
    const double t = radical_distance(length, w[i], w[j]);
    const Vec3 m = q[i] + t * n;
    // F_in is the face (i, j, in), opposite vertex `out`.
    const double area = 0.5 * (face_centre[out] - face_centre[in]).cross(centre - m).dot(n);
    if (owner[i] >= 0) {
      volume[owner[i]] += t * area / 3.0;
      if (t < std::sqrt(w[i])) note_overlap(overlaps_[owner[i]], particle[j], d);
    }
    if (owner[j] >= 0) {
      volume[owner[j]] += (length - t) * area / 3.0;
      if (length - t < std::sqrt(w[j])) note_overlap(overlaps_[owner[j]], particle[i], -d);
    }
  }
}

void CellSums::finish() {
  for (std::size_t i = 0; i < radius.size(); ++i) {
    faces[i] = present[i] ? 2 + incident[i] / 2 : 0;
    const double ri = radius[i];
    for (const Overlap& o : overlaps_[i]) {
      const double length = o.d.norm();
      const double rj = radius[o.particle];
      const double t = radical_distance(length, ri * ri, rj * rj);
      caps[i] += cap_volume(ri, t);
      cap_planes[i].push_back({o.d / length, t});
    }
  }
}

}  // namespace mm::coarse::power
