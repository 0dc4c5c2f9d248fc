#pragma once
// Stress averaged over the whole (periodic, orthogonal) box of one snapshot:
//   contact stress   sigma_c = (1/V) sum_contacts f (x) l      f on i by j, l = x_i - x_j (min. image)
//   kinetic stress   sigma_k = (1/V) sum_particles m (v - u) (x) (v - u)
//   stress = sigma_c + sigma_k, compressive positive; sigma(a,b) = (1/V) sum f_a l_b.
// u is the mass-weighted mean velocity (our fluctuation definition) or zero (what LAMMPS
// `compute pressure` does: its thermo_temp ke tensor is sum m v v of the dumped velocities).
// LAMMPS's pxy = (1/V) sum l_x f_y is our stress(1, 0) (the tensor is not symmetric in dynamics).
#include <Eigen/Core>
#include <cstddef>

#include "coarse/snapshot.hpp"

namespace mm::coarse {

struct BoxAverage {
  Eigen::Matrix3d kinetic_stress = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d contact_stress = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d stress = Eigen::Matrix3d::Zero();
  double volume_fraction = 0.0;  // sum 4/3 pi r^3 / V (overlaps not subtracted)
  double coordination = 0.0;     // 2 contacts / N
  std::size_t contacts = 0;
};

struct BoxAverageOptions {
  bool subtract_mean_velocity = true;  // false: LAMMPS's kinetic term
};

// Throws std::invalid_argument for a triclinic box (needs the cell matrix), a snapshot without
// contacts, contacts naming unknown ids, or velocities without masses.
BoxAverage box_average(const Snapshot& snapshot, const BoxAverageOptions& options = {});

}  // namespace mm::coarse
