#pragma once
// The regular periodic grid the fields live on, and the linear "sums" deposited on it.
//
// Nodes sit at cell centres: x_i = lo + (i + 1/2) h, i = 0..n-1, h = L/n per axis, so the box
// integral of a field is h_x h_y h_z times the sum over nodes. Storage is node-major
// (node * field_sums::count + component), node = (k * ny + j) * nx + i (x fastest), the order
// HDF5/XDMF see as [nz][ny][nx][component].
//
// Every quantity that is linear in the particles (rho, nu, j, K, sigma_c, fabric sums) is a "sum"
// component; the nonlinear fields (V = j/rho, sigma_k = K - j j / rho, Z, normalised fabric) are
// formed from the sums only after averaging (over frames, over profile directions).
#include <array>
#include <vector>

#include "coarse/snapshot.hpp"

namespace mm::coarse {

namespace field_sums {
// Components of one node. Symmetric tensors keep 6 entries in the order xx, xy, xz, yy, yz, zz.
constexpr int mass = 0;            // rho = sum m phi
constexpr int volume = 1;          // nu = sum (4/3 pi a^3) phi
constexpr int momentum = 2;        // j = sum m v phi (3)
constexpr int kinetic = 5;         // K = sum m v v phi (6, symmetric)
constexpr int number = 11;         // n = sum phi
constexpr int contact_number = 12; // sum C_i phi (C_i: contacts of particle i)
constexpr int fabric = 13;         // sum_i phi sum_{c in i} n n (6)
constexpr int volume_fabric = 19;  // sum_i V_i phi sum_{c in i} n n (6)
constexpr int cell_volume = 25;    // sum V_cell,i phi (power cell of i; 0 when not computed)
constexpr int particle_count = 26; // components 0..25 are deposited by particles
constexpr int contact_stress = 26; // sum_c f (x) l psi_c (9, full, row-major: f_a l_b)
constexpr int count = 35;
constexpr std::array<int, 6> sym_a{0, 0, 0, 1, 1, 2}, sym_b{0, 1, 2, 1, 2, 2};
}  // namespace field_sums

struct GridSpec {
  static constexpr std::size_t max_nodes = std::size_t(1) << 22;  // e.g. 161^3
  std::array<int, 3> n{1, 1, 1};
  Vec3 lo = Vec3::Zero();
  Vec3 length = Vec3::Ones();

  static GridSpec for_box(const Box& box, std::array<int, 3> n);
  double spacing(int axis) const { return length[axis] / n[axis]; }
  double cell_volume() const { return length.prod() / (double(n[0]) * n[1] * n[2]); }
  std::size_t nodes() const { return std::size_t(n[0]) * n[1] * n[2]; }
  double node(int axis, int i) const { return lo[axis] + (i + 0.5) * spacing(axis); }
  std::size_t index(int i, int j, int k) const { return (std::size_t(k) * n[1] + j) * n[0] + i; }
};

struct FieldSums {
  GridSpec grid;
  std::vector<double> data;  // nodes * field_sums::count
  int frames = 0;            // number of snapshots added (the averages divide by it)

  explicit FieldSums(const GridSpec& g) : grid(g), data(g.nodes() * field_sums::count, 0.0) {}
  double* at(std::size_t node) { return data.data() + node * field_sums::count; }
  const double* at(std::size_t node) const { return data.data() + node * field_sums::count; }
  // Box integral of component c, divided by frames (0 frames: the raw sum).
  double integral(int c) const;
  void add(const FieldSums& other);  // same grid; frames add up
};

}  // namespace mm::coarse
