#include "sim/engine/particles.hpp"

#include <numbers>

namespace mm::sim {

void Particles::set_solid_spheres(double density) {
  for (std::size_t i = 0; i < size(); ++i)
    mass[i] = density * 4.0 / 3.0 * std::numbers::pi * radius[i] * radius[i] * radius[i];
  set_inverse_masses();
}

void Particles::set_inverse_masses() {
  const bool rotation = has_rotation();
  inv_mass.resize(size());
  if (rotation) inv_inertia.resize(size());
  for (std::size_t i = 0; i < size(); ++i) {
    inv_mass[i] = 1.0 / mass[i];
    if (rotation) inv_inertia[i] = 1.0 / (0.4 * mass[i] * radius[i] * radius[i]);
  }
}

}  // namespace mm::sim
