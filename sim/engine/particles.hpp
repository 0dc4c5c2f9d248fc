#pragma once
// Particle state. What the force loop reads or writes of a neighbour is packed per particle, one
// cache line (or half of one) per record: its position and radius, its velocities, its force and
// torque. A neighbour then costs 3 lines, where 16 separate arrays cost 16 (cachegrind, N = 2e5),
// and threads at a border never write the same line. The rest stays one array per quantity.
// Rotation (omega, torque, 1/I) is carried only when the scene has friction.
#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace mm::sim {

// Where a particle is and how big: all that pass 1 of the force loop reads of a neighbour.
struct alignas(32) Point {
  double x, y, z;  // wrapped into [0, L) of the periodic box
  double radius;
};
// Non-affine velocity (the affine part is the box's) and angular velocity. The padding lanes stay
// 0: the integrator works on whole 4-lane halves.
struct alignas(64) Motion {
  double vx, vy, vz, unused_v;
  double wx, wy, wz, unused_w;
};
// Force and torque. The padding lanes stay 0 too.
struct alignas(64) Load {
  double fx, fy, fz, unused_f;
  double tx, ty, tz, unused_t;
};
static_assert(sizeof(Point) == 32 && sizeof(Motion) == 64 && sizeof(Load) == 64);

// The records as flat arrays of doubles, for the vectorised loops: particle i's field c is at
// [kStride * i + c] (GCC vectorises through plain double pointers, not through the structs).
inline constexpr std::size_t kPointStride = 4, kRecordStride = 8;
inline constexpr std::size_t kRotationLane = 4;  // omega and torque start here in Motion and Load

// One named per-particle column of doubles (the layout checkpoints keep): `count` values,
// `stride` doubles apart. D is double or const double.
template <class D> struct Column {
  std::string name;
  D* first;
  std::size_t stride, count;
  D& operator[](std::size_t i) const { return first[i * stride]; }
};

struct Particles {
  std::vector<std::int64_t> id;
  std::vector<Point> point;
  std::vector<Motion> motion;
  std::vector<Load> load;
  std::vector<double> mass, inv_mass, inv_inertia;  // inv_inertia: frictional scenes only
  // Index of each particle in the input order, which every output keeps: the engine renumbers
  // particles in space (spatial_sort.hpp), outputs write particle i at home[i].
  std::vector<std::uint32_t> home;

  std::size_t size() const { return point.size(); }
  bool has_rotation() const { return rotation_; }

  void resize(std::size_t n, bool rotation) {
    point.assign(n, Point{});
    motion.assign(n, Motion{});
    load.assign(n, Load{});
    for (auto* v : {&mass, &inv_mass}) v->assign(n, 0.0);
    inv_inertia.assign(rotation ? n : 0, 0.0);
    rotation_ = rotation;
    id.resize(n);
    set_input_order();
  }
  // Adds or drops rotation: omega and torque are zeroed, 1/I is set by set_inverse_masses.
  void set_rotation(bool rotation) {
    for (Motion& m : motion) m.wx = m.wy = m.wz = 0.0;
    for (Load& l : load) l.tx = l.ty = l.tz = 0.0;
    inv_inertia.assign(rotation ? size() : 0, 0.0);
    rotation_ = rotation;
  }
  // home = 0, 1, ..., n-1: the current order is the input order.
  void set_input_order() {
    home.resize(size());
    for (std::size_t i = 0; i < home.size(); ++i) home[i] = static_cast<std::uint32_t>(i);
  }

  // The records as doubles (a record's first member is at its address: standard layout).
  double* point_data() { return reinterpret_cast<double*>(point.data()); }
  const double* point_data() const { return reinterpret_cast<const double*>(point.data()); }
  double* motion_data() { return reinterpret_cast<double*>(motion.data()); }
  const double* motion_data() const { return reinterpret_cast<const double*>(motion.data()); }
  double* load_data() { return reinterpret_cast<double*>(load.data()); }
  const double* load_data() const { return reinterpret_cast<const double*>(load.data()); }

  // Every per-particle double with its field name, for code that treats them all alike
  // (checkpoints). Rotation columns are empty without rotation. P is Particles or const Particles.
  template <class P> static auto columns(P& p) {
    using D = std::conditional_t<std::is_const_v<P>, const double, double>;
    const std::size_t n = p.size(), nr = p.has_rotation() ? n : 0;
    D* pt = p.point_data();
    D* mo = p.motion_data();
    D* lo = p.load_data();
    return std::vector<Column<D>>{
        {"x", pt, kPointStride, n},           {"y", pt + 1, kPointStride, n},
        {"z", pt + 2, kPointStride, n},       {"vx", mo, kRecordStride, n},
        {"vy", mo + 1, kRecordStride, n},     {"vz", mo + 2, kRecordStride, n},
        {"fx", lo, kRecordStride, n},         {"fy", lo + 1, kRecordStride, n},
        {"fz", lo + 2, kRecordStride, n},     {"wx", mo + 4, kRecordStride, nr},
        {"wy", mo + 5, kRecordStride, nr},    {"wz", mo + 6, kRecordStride, nr},
        {"tx", lo + 4, kRecordStride, nr},    {"ty", lo + 5, kRecordStride, nr},
        {"tz", lo + 6, kRecordStride, nr},    {"radius", pt + 3, kPointStride, n},
        {"mass", p.mass.data(), 1, n},        {"inv_mass", p.inv_mass.data(), 1, n},
        {"inv_inertia", p.inv_inertia.data(), 1, nr}};
  }

  // One column's values in a vector ("x", "vx", "fx", ...: the names of columns()).
  std::vector<double> column_values(const std::string& name) const;

  // Mass of solid spheres of the given density from the radii already set, then the inverses.
  void set_solid_spheres(double density);
  // 1/m and, with rotation, 1/I = 1/(2/5 m a^2) of solid spheres, from mass and radius.
  void set_inverse_masses();

 private:
  bool rotation_ = false;
};

}  // namespace mm::sim
