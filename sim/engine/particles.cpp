#include "sim/engine/particles.hpp"

#include <numbers>
#include <stdexcept>

namespace mm::sim {

void Particles::set_solid_spheres(double density) {
  for (std::size_t i = 0; i < size(); ++i) {
    const double a = point[i].radius;
    mass[i] = density * 4.0 / 3.0 * std::numbers::pi * a * a * a;
  }
  set_inverse_masses();
}

std::vector<double> Particles::column_values(const std::string& name) const {
  for (const auto& column : columns(*this))
    if (column.name == name) {
      std::vector<double> values(column.count);
      for (std::size_t i = 0; i < column.count; ++i) values[i] = column[i];
      return values;
    }
  throw std::invalid_argument("no particle column named `" + name + "`");
}

void Particles::set_inverse_masses() {
  const bool rotation = has_rotation();
  inv_mass.resize(size());
  if (rotation) inv_inertia.resize(size());
  for (std::size_t i = 0; i < size(); ++i) {
    inv_mass[i] = 1.0 / mass[i];
    if (rotation) inv_inertia[i] = 1.0 / (0.4 * mass[i] * point[i].radius * point[i].radius);
  }
}

}  // namespace mm::sim
