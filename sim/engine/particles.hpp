#pragma once
// Particle state in structure-of-arrays form: the force loop streams through x, y, z, ... with
// unit stride. Rotation arrays exist only when the scene has friction.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace mm::sim {

struct Particles {
  std::vector<std::int64_t> id;
  std::vector<double> x, y, z;     // wrapped into [0, L) of the periodic box
  std::vector<double> vx, vy, vz;  // non-affine velocities (the affine part is the box's)
  std::vector<double> fx, fy, fz;
  std::vector<double> wx, wy, wz;  // angular velocity (frictional scenes only)
  std::vector<double> tx, ty, tz;  // torque (frictional scenes only)
  std::vector<double> radius, mass, inv_mass, inv_inertia;
  // Index of each particle in the input order, which every output keeps: the engine renumbers
  // particles in space (spatial_sort.hpp), outputs write particle i at home[i].
  std::vector<std::uint32_t> home;

  std::size_t size() const { return x.size(); }

  void resize(std::size_t n, bool rotation) {
    for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &fx, &fy, &fz, &radius, &mass, &inv_mass})
      v->assign(n, 0.0);
    for (auto* v : {&wx, &wy, &wz, &tx, &ty, &tz, &inv_inertia}) v->assign(rotation ? n : 0, 0.0);
    id.resize(n);
    set_input_order();
  }
  // home = 0, 1, ..., n-1: the current order is the input order.
  void set_input_order() {
    home.resize(size());
    for (std::size_t i = 0; i < home.size(); ++i) home[i] = static_cast<std::uint32_t>(i);
  }
  bool has_rotation() const { return !wx.empty(); }

  // Every per-particle double array with its field name, for code that treats them all alike
  // (checkpoints, spatial renumbering, huge pages). P is Particles or const Particles.
  template <class P> static auto double_arrays(P& p) {
    using Array = decltype(&p.x);
    return std::vector<std::pair<std::string, Array>>{
        {"x", &p.x},   {"y", &p.y},   {"z", &p.z},   {"vx", &p.vx}, {"vy", &p.vy}, {"vz", &p.vz},
        {"fx", &p.fx}, {"fy", &p.fy}, {"fz", &p.fz}, {"wx", &p.wx}, {"wy", &p.wy}, {"wz", &p.wz},
        {"tx", &p.tx}, {"ty", &p.ty}, {"tz", &p.tz}, {"radius", &p.radius}, {"mass", &p.mass},
        {"inv_mass", &p.inv_mass}, {"inv_inertia", &p.inv_inertia}};
  }

  // Mass of solid spheres of the given density from the radii already set, then the inverses.
  void set_solid_spheres(double density);
  // 1/m and, with rotation, 1/I = 1/(2/5 m a^2) of solid spheres, from mass and radius.
  void set_inverse_masses();
};

}  // namespace mm::sim
