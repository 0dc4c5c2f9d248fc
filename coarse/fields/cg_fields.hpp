#pragma once
// The continuum fields formed from averaged sums (Weinhart et al. 2012 / MercuryCG definitions):
//   density            rho = sum m phi                         [mass/length^3]
//   volume_fraction    nu  = sum V_p phi                       [-]
//   momentum           j   = sum m v phi                       [mass/(length^2 time)]
//   velocity           V   = j / rho                           [length/time] (0 where rho = 0)
//   kinetic_tensor     K   = sum m v (x) v phi                 [stress]
//   kinetic_stress     sigma_k = K - j (x) j / rho             (= sum m v' (x) v' phi, v' = v - V(r))
//   contact_stress     sigma_c = sum_c f_c (x) l_c psi_c       (full 3x3, f on i by j, l = x_i - x_j)
//   stress             sigma = sigma_k + sigma_c               (compressive-positive)
//   number_density     n = sum phi                             [1/length^3]
//   coordination       Z = sum C_i phi / sum phi               [-]
//   fabric             F = sum_i phi sum_{c in i} n n / sum_i C_i phi   (trace 1)
//   fabric_deviator    F - I/3;  fabric_anisotropy  a = sqrt(3/2 F':F') (0 isotropic, 1 uniaxial)
//   volume_fabric      F_v = sum_i V_i phi sum_{c in i} n n    (trace = sum V_i C_i phi ~ nu Z)
//   cell_volume_density  sum V_cell,i phi  (only with power cells: integrates to the box volume)
//   voronoi_volume_fraction  (sum V_i phi)/(sum V_cell,i phi)  (local nu from the power cells)
// Tensors are stored row-major (component 3a + b is the (a, b) entry).
#include <string>
#include <vector>

#include "coarse/fields/cg_sources.hpp"
#include "coarse/fields/field_grid.hpp"

namespace mm::coarse {

struct Field {
  std::string name;
  int components = 1;  // 1, 3 or 9
  std::string unit;    // in the trajectory's units
  std::vector<double> values;  // node-major: node * components + component
};

struct CgFields {
  GridSpec grid;
  int frames = 0;
  std::vector<Field> fields;
  const Field& get(const std::string& name) const;
};

// Derived fields from sums averaged over their frames.
CgFields form_fields(const FieldSums& sums);

// The sums averaged over the axes marked true (those axes get n = 1): 1D/2D profiles and, with all
// three, the box average of the grid.
FieldSums average_over_axes(const FieldSums& sums, std::array<bool, 3> axes);

// The exact box average (the w -> infinity limit): every particle and contact deposits its charge
// divided by the box volume on a 1x1x1 grid (frames = 1).
FieldSums box_average_sums(const CgSources& sources);

}  // namespace mm::coarse
