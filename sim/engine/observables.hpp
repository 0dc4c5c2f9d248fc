#pragma once
// Macroscopic observables of the paper (Sect. 3.1), from the last measured force evaluation:
// stress (compressive-positive, kinetic + contact), P* = P/k* with k* = k/(2<a>), C = M/N with
// M the number of contact ends (2 per contact), C4* = M4/N4 over particles with >= 4 contacts,
// the fractions of particles with 0..5 and 6-or-more contacts, the iteratively rattler-corrected
// coordination (coarse/trajectory/contact_network.hpp; needs the contact records), and energies.
#include <Eigen/Core>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "sim/engine/system.hpp"

namespace mm::sim {

struct Observables {
  double nu = 0.0, box_length = 0.0;
  Eigen::Matrix3d stress_contact = Eigen::Matrix3d::Zero(), stress_kinetic = Eigen::Matrix3d::Zero();
  double p = 0.0, p_star = 0.0, p_kinetic = 0.0, p_contact = 0.0;
  std::size_t contacts = 0;
  double c = 0.0, c4_star = 0.0, n4_fraction = 0.0;
  // NaN when measured without contact records
  double c_rattler_free = 0.0, nonrattler_fraction = 0.0;
  std::array<double, 7> fraction{};  // particles with 0, 1, ..., 5, >= 6 contacts
  double e_kin = 0.0, e_rot = 0.0, e_elastic = 0.0, w_deformation = 0.0;
  double e_dissipated_sum = 0.0;  // System::dissipated_energy(): the dissipation counted term by term
};

// `pairs`: the contacts of the last (measured) step; null leaves the rattler-corrected values NaN.
Observables measure_observables(const System& s, const ContactPairs* pairs = nullptr);

// Column names and values in the order of observables.csv (after step, time, phase, phase_kind).
// e_dissipated closes the balance: W_deformation - (E_mech - E_mech at the start);
// e_dissipated_sum is the dissipation counted term by term, and e_budget_error =
// e_dissipated - e_dissipated_sum what the integrator's energy error leaves (docs/reliability.md).
std::vector<std::pair<std::string, double>> observable_columns(const Observables& o,
                                                               double initial_mechanical_energy);

}  // namespace mm::sim
