#pragma once
// Quasi-static hysteretic force along a prescribed overlap history (the paper's Fig. 1).
#include <vector>

#include "sim/contact/contact_params.hpp"

namespace mm::sim {

// Force (no viscous part) at each overlap in order, for spheres of radii a1 and a2.
// An overlap <= 0 gives zero force and ends the contact: its history is forgotten.
std::vector<double> hysteretic_force_curve(const ContactParams& p, double a1, double a2,
                                           const std::vector<double>& overlaps);

}  // namespace mm::sim
