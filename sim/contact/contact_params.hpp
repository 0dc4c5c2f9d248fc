#pragma once
// Material parameters of the contact law, as the scene file's [contact] table gives them
// (paper, Table 1). Absolute values are derived once here so the force loop never divides.

namespace mm::sim {

// How delta_max moves while the contact sits on the adhesive branch -kc*delta.
enum class AdhesiveUpdate {
  consistent_k2,  // solve k2(delta_max)*(delta - delta_0(delta_max)) = -kc*delta (default)
  current_k2,     // MercuryDPM: delta_max = (k2 + kc)/(k2 - k1) * delta with the k2 before the move
};

// Which normal force bounds the tangential force in the Coulomb law.
enum class CoulombNormal {
  total,      // |f_n| including the adhesive and viscous parts (MercuryDPM, default)
  repulsive,  // f_n + kc*delta, clipped at 0 (Luding 2008, LAMMPS documentation)
};

// Lever arm of the angular velocities in the relative tangential velocity at the contact.
enum class TangentialArm {
  contact_point,  // a - delta/2, the distance from the centre to the contact point (MercuryDPM)
  radius,         // a, the full radius (LAMMPS pair granular and gran/*)
};

struct ContactParams {
  double k = 1.5e5;                  // k = k2hat, elastic (un/reloading limit) stiffness
  double k1_over_k = 0.666;          // plastic loading stiffness
  double kc_over_k = 0.0;            // adhesive stiffness
  double phi_f = 0.05;               // plastic flow limit; not given in the paper (Luding 2008)
  double gamma_n = 1000.0;           // normal viscosity
  double kt_over_k = 0.2866;         // tangential spring
  double mu_s = 0.5;                 // static friction (stick test)
  double mu_d = 0.5;                 // dynamic friction (sliding force)
  double gammat_over_gamma = 0.2;    // tangential viscosity
  double gammab_over_gamma = 0.15;   // background damping of velocities
  double gammabr_over_gamma = 0.03;  // background damping of angular velocities
  AdhesiveUpdate adhesive_update = AdhesiveUpdate::consistent_k2;
  CoulombNormal coulomb_normal = CoulombNormal::total;
  TangentialArm tangential_arm = TangentialArm::contact_point;

  double k2hat() const { return k; }
  double k1() const { return k1_over_k * k; }
  double kc() const { return kc_over_k * k; }
  double kt() const { return kt_over_k * k; }
  double gamma_t() const { return gammat_over_gamma * gamma_n; }
  double gamma_b() const { return gammab_over_gamma * gamma_n; }
  double gamma_br() const { return gammabr_over_gamma * gamma_n; }
  // k1 < k2hat and phi_f > 0: the normal law has plastic history (otherwise it is k2hat*delta).
  bool plastic() const { return k1_over_k < 1.0 && phi_f > 0.0; }
  // A scene with mu_s = mu_d = 0 carries no tangential state and no rotation.
  bool frictional() const { return mu_s > 0.0 || mu_d > 0.0; }
};

}  // namespace mm::sim
