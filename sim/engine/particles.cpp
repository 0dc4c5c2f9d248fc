#include "sim/engine/particles.hpp"

#include <numbers>

namespace mm::sim {

void Particles::set_solid_spheres(double density) {
  const bool rotation = has_rotation();
  if (rotation) inv_inertia.resize(size());
  for (std::size_t i = 0; i < size(); ++i) {
    const double a = radius[i];
    mass[i] = density * 4.0 / 3.0 * std::numbers::pi * a * a * a;
    inv_mass[i] = 1.0 / mass[i];
    if (rotation) inv_inertia[i] = 1.0 / (0.4 * mass[i] * a * a);
  }
}

}  // namespace mm::sim
