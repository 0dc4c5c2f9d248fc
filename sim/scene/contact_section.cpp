#include "sim/scene/contact_section.hpp"

#include <limits>

namespace mm::sim {

ContactParams read_contact_section(const toml::value& table) {
  TomlTable t(table, "[contact]");
  ContactParams p;
  const double inf = std::numeric_limits<double>::infinity();
  p.k = t.number_in("k", 0.0, inf, std::nullopt, true);
  // k1 <= k2hat: plastic loading is never stiffer than elastic unloading (eq. 1).
  p.k1_over_k = t.number_in("k1_over_k", 0.0, 1.0, 1.0, true);
  p.kc_over_k = t.number_in("kc_over_k", 0.0, inf, 0.0);
  p.phi_f = t.number_in("phi_f", 0.0, 1.0, 0.05);
  p.gamma_n = t.number_in("gamma_n", 0.0, inf, 0.0);
  p.mu_s = t.number_in("mu_s", 0.0, inf, 0.0);
  p.mu_d = t.number_in("mu_d", 0.0, inf, p.mu_s);
  if (p.mu_d > p.mu_s) t.fail("mu_d", "`mu_d` in [contact] must not exceed `mu_s`");
  const bool friction = p.frictional();
  p.kt_over_k = t.number_in("kt_over_k", 0.0, inf, friction ? std::nullopt : std::optional(0.0),
                            friction);
  p.gammat_over_gamma = t.number_in("gammat_over_gamma", 0.0, inf, 0.0);
  p.gammab_over_gamma = t.number_in("gammab_over_gamma", 0.0, inf, 0.0);
  p.gammabr_over_gamma = t.number_in("gammabr_over_gamma", 0.0, inf, 0.0);
  const std::string update =
      t.choice("adhesive_update", {"consistent_k2", "current_k2"}, "consistent_k2");
  p.adhesive_update =
      update == "current_k2" ? AdhesiveUpdate::current_k2 : AdhesiveUpdate::consistent_k2;
  const std::string normal = t.choice("coulomb_normal", {"total", "repulsive"}, "total");
  p.coulomb_normal = normal == "repulsive" ? CoulombNormal::repulsive : CoulombNormal::total;
  const std::string arm = t.choice("tangential_arm", {"contact_point", "radius"}, "contact_point");
  p.tangential_arm = arm == "radius" ? TangentialArm::radius : TangentialArm::contact_point;
  t.reject_unknown_keys();
  return p;
}

}  // namespace mm::sim
