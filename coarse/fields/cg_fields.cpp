#include "coarse/fields/cg_fields.hpp"

#include <cmath>
#include <stdexcept>

namespace mm::coarse {

const Field& CgFields::get(const std::string& name) const {
  for (const auto& f : fields)
    if (f.name == name) return f;
  throw std::out_of_range("no field named " + name);
}

namespace {
namespace fs = field_sums;

void sym_to_full(const double* s, double* full) {
  for (int t = 0; t < 6; ++t) {
    full[3 * fs::sym_a[t] + fs::sym_b[t]] = s[t];
    full[3 * fs::sym_b[t] + fs::sym_a[t]] = s[t];
  }
}
}  // namespace

CgFields form_fields(const FieldSums& sums) {
  CgFields out;
  out.grid = sums.grid;
  out.frames = sums.frames;
  const std::size_t n = sums.grid.nodes();
  const double inv_frames = 1.0 / (sums.frames > 0 ? sums.frames : 1);
  auto add = [&](const char* name, int comps, const char* unit) -> std::vector<double>& {
    out.fields.push_back({name, comps, unit, std::vector<double>(n * comps, 0.0)});
    return out.fields.back().values;
  };
  // Reserve so the references below stay valid.
  out.fields.reserve(16);
  auto& rho = add("density", 1, "mass/length^3");
  auto& nu = add("volume_fraction", 1, "1");
  auto& j = add("momentum", 3, "mass/(length^2 time)");
  auto& vel = add("velocity", 3, "length/time");
  auto& kin = add("kinetic_tensor", 9, "mass/(length time^2)");
  auto& sk = add("kinetic_stress", 9, "mass/(length time^2)");
  auto& sc = add("contact_stress", 9, "mass/(length time^2)");
  auto& st = add("stress", 9, "mass/(length time^2)");
  auto& num = add("number_density", 1, "1/length^3");
  auto& z = add("coordination", 1, "1");
  auto& fab = add("fabric", 9, "1");
  auto& dev = add("fabric_deviator", 9, "1");
  auto& ani = add("fabric_anisotropy", 1, "1");
  auto& vfab = add("volume_fabric", 9, "1");
  // Voronoi fields only when the sums carry power-cell volumes (cg --voronoi).
  bool with_cells = false;
  for (std::size_t i = 0; i < n && !with_cells; ++i) with_cells = sums.at(i)[fs::cell_volume] > 0.0;
  std::vector<double>* cell = with_cells ? &add("cell_volume_density", 1, "1") : nullptr;
  std::vector<double>* nu_vor = with_cells ? &add("voronoi_volume_fraction", 1, "1") : nullptr;

  for (std::size_t i = 0; i < n; ++i) {
    double s[fs::count];
    for (int c = 0; c < fs::count; ++c) s[c] = sums.at(i)[c] * inv_frames;
    rho[i] = s[fs::mass];
    nu[i] = s[fs::volume];
    num[i] = s[fs::number];
    const bool has_mass = s[fs::mass] > 0.0;
    for (int a = 0; a < 3; ++a) {
      j[3 * i + a] = s[fs::momentum + a];
      vel[3 * i + a] = has_mass ? s[fs::momentum + a] / s[fs::mass] : 0.0;
    }
    sym_to_full(s + fs::kinetic, &kin[9 * i]);
    for (int e = 0; e < 9; ++e) {
      const int a = e / 3, b = e % 3;
      sk[9 * i + e] = kin[9 * i + e] - (has_mass ? s[fs::momentum + a] * s[fs::momentum + b] / s[fs::mass] : 0.0);
      sc[9 * i + e] = s[fs::contact_stress + e];
      st[9 * i + e] = sk[9 * i + e] + sc[9 * i + e];
    }
    z[i] = s[fs::number] > 0.0 ? s[fs::contact_number] / s[fs::number] : 0.0;
    if (with_cells) {
      (*cell)[i] = s[fs::cell_volume];
      (*nu_vor)[i] = s[fs::cell_volume] > 0.0 ? s[fs::volume] / s[fs::cell_volume] : 0.0;
    }
    sym_to_full(s + fs::volume_fabric, &vfab[9 * i]);
    if (s[fs::contact_number] > 0.0) {
      double f[9];
      sym_to_full(s + fs::fabric, f);
      double norm2 = 0.0;
      for (int e = 0; e < 9; ++e) {
        fab[9 * i + e] = f[e] / s[fs::contact_number];
        dev[9 * i + e] = fab[9 * i + e] - (e % 4 == 0 ? 1.0 / 3.0 : 0.0);
        norm2 += dev[9 * i + e] * dev[9 * i + e];
      }
      ani[i] = std::sqrt(1.5 * norm2);
    }
  }
  return out;
}

FieldSums average_over_axes(const FieldSums& sums, std::array<bool, 3> axes) {
  GridSpec g = sums.grid;
  for (int a = 0; a < 3; ++a)
    if (axes[a]) g.n[a] = 1;
  FieldSums out(g);
  out.frames = sums.frames;
  const GridSpec& s = sums.grid;
  const double share = double(g.nodes()) / double(s.nodes());
  for (int k = 0; k < s.n[2]; ++k)
    for (int jj = 0; jj < s.n[1]; ++jj)
      for (int i = 0; i < s.n[0]; ++i) {
        const double* from = sums.at(s.index(i, jj, k));
        double* to = out.at(g.index(axes[0] ? 0 : i, axes[1] ? 0 : jj, axes[2] ? 0 : k));
        for (int c = 0; c < fs::count; ++c) to[c] += from[c] * share;
      }
  return out;
}

FieldSums box_average_sums(const CgSources& src) {
  GridSpec g;
  g.lo = src.box.lo;
  g.length = src.box.lengths();
  FieldSums out(g);
  const double inv_v = 1.0 / src.box.volume();
  double* node = out.at(0);
  for (const auto& q : src.particle)
    for (int c = 0; c < fs::particle_count; ++c) node[c] += q[c] * inv_v;
  for (const auto& fl : src.contact)
    for (int e = 0; e < 9; ++e) node[fs::contact_stress + e] += fl[e] * inv_v;
  out.frames = 1;
  return out;
}

}  // namespace mm::coarse
