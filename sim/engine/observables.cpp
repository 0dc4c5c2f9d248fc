#include "sim/engine/observables.hpp"

#include <limits>

#include "coarse/trajectory/contact_network.hpp"

namespace mm::sim {

Observables measure_observables(const System& s, const ContactPairs* pairs) {
  Observables o;
  const Particles& p = s.particles();
  const std::size_t n = p.size();
  const double V = s.box().volume();
  o.nu = s.volume_fraction();
  o.box_length = s.box().length;
  o.stress_contact = s.last_sums().virial / V;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d v(p.vx[i], p.vy[i], p.vz[i]);
    o.stress_kinetic += p.mass[i] * v * v.transpose();
  }
  o.stress_kinetic /= V;
  o.p_contact = o.stress_contact.trace() / 3.0;
  o.p_kinetic = o.stress_kinetic.trace() / 3.0;
  o.p = o.p_contact + o.p_kinetic;
  double mean_radius = 0.0;
  for (double a : p.radius) mean_radius += a;
  mean_radius /= static_cast<double>(n);
  o.p_star = o.p / (s.params().k2hat() / (2.0 * mean_radius));
  o.contacts = s.last_sums().contacts;
  o.c = 2.0 * static_cast<double>(o.contacts) / static_cast<double>(n);
  // One definition of every coordination measure, shared with the analysis of foreign dumps;
  // without the contacts' pairs only the count-based ones.
  coarse::CoordinationStats st;
  if (pairs) {
    st = coarse::coordination_stats(n, pairs->i, pairs->j);
  } else {
    st = coarse::count_statistics(s.contact_counts(), o.contacts);
    st.c_rattler_free = st.nonrattler_fraction = std::numeric_limits<double>::quiet_NaN();
  }
  o.fraction = st.fraction;
  o.c4_star = st.c4_star;
  o.n4_fraction = st.n4_fraction;
  o.c_rattler_free = st.c_rattler_free;
  o.nonrattler_fraction = st.nonrattler_fraction;
  o.e_kin = s.kinetic_energy();
  o.e_rot = s.rotational_energy();
  o.e_elastic = s.last_sums().elastic_energy;
  o.w_deformation = s.deformation_work();
  o.e_dissipated_sum = s.dissipated_energy();
  return o;
}

std::vector<std::pair<std::string, double>> observable_columns(const Observables& o,
                                                               double initial_mechanical_energy) {
  const double closure = o.w_deformation - (o.e_kin + o.e_rot + o.e_elastic - initial_mechanical_energy);
  std::vector<std::pair<std::string, double>> c = {
      {"nu", o.nu}, {"box_length", o.box_length}, {"p", o.p}, {"p_star", o.p_star},
      {"p_kinetic", o.p_kinetic}, {"p_contact", o.p_contact}};
  const char* axes = "xyz";
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      c.emplace_back(std::string("sigma_") + axes[a] + axes[b],
                     o.stress_contact(a, b) + o.stress_kinetic(a, b));
  c.insert(c.end(), {{"contacts", static_cast<double>(o.contacts)}, {"c", o.c},
                     {"c4_star", o.c4_star}, {"n4_fraction", o.n4_fraction},
                     {"c_rattler_free", o.c_rattler_free}, {"nonrattler_fraction", o.nonrattler_fraction}});
  for (int k = 0; k < 6; ++k) c.emplace_back("f" + std::to_string(k), o.fraction[k]);
  c.emplace_back("f6plus", o.fraction[6]);
  c.insert(c.end(), {{"e_kin", o.e_kin}, {"e_rot", o.e_rot}, {"e_elastic", o.e_elastic},
                     {"w_deformation", o.w_deformation},
                     {"e_dissipated", closure}, {"e_dissipated_sum", o.e_dissipated_sum},
                     {"e_budget_error", closure - o.e_dissipated_sum}});
  return c;
}

}  // namespace mm::sim
