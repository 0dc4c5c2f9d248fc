#pragma once
// Linear hysteretic, adhesive, elasto-plastic normal force (Luding 2008; paper eq. (1)-(2)).
//
//   f = k1*delta               virgin loading            (delta >= delta_max, below delta_max*)
//   f = k2*(delta - delta_0)   un/reloading              delta_0 = (1 - k1/k2)*delta_max
//   f = -kc*delta              adhesive limit            (delta_max moves with the contact)
//   k2(delta_max) = k1 + (k2hat - k1)*delta_max/delta_max*, and k2hat once delta_max >= delta_max*,
//   delta_max* = k2hat/(k2hat - k1) * phi_f * 2*a12,  a12 = a1*a2/(a1 + a2).
// delta_max is capped at delta_max*: beyond it the force follows the limit branch of slope k2hat
// through (delta_max*, k1*delta_max*), as MercuryDPM, YADE and LIGGGHTS do. k1 = k2hat or
// phi_f = 0 make the law the linear spring k2hat*delta exactly.

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/contact/contact_params.hpp"

namespace mm::sim {

// The part of the law that depends on the pair (through a12), computed once per pair or contact.
struct LudingPairLaw {
  double k1 = 0, k2hat = 0, kc = 0;
  double delta_max_star = 0;   // overlap beyond which k2 = k2hat (infinite when purely elastic)
  double slope = 0;            // (k2hat - k1)/delta_max*, dk2/d(delta_max) in the interpolated regime
  bool elastic = true;         // k1 = k2hat or phi_f = 0: linear spring k2hat, no plastic state
  AdhesiveUpdate update = AdhesiveUpdate::consistent_k2;

  LudingPairLaw() = default;
  LudingPairLaw(const ContactParams& p, double a12)
      : k1(p.k1()), k2hat(p.k2hat()), kc(p.kc()), update(p.adhesive_update) {
    elastic = !p.plastic();
    if (elastic) {
      delta_max_star = std::numeric_limits<double>::infinity();
      slope = 0.0;
    } else {
      delta_max_star = k2hat / (k2hat - k1) * p.phi_f * 2.0 * a12;
      slope = (k2hat - k1) / delta_max_star;
    }
  }

  // Un/reloading stiffness for a given history, eq. (2).
  double k2(double delta_max) const {
    if (elastic || delta_max >= delta_max_star) return k2hat;
    return k1 + slope * delta_max;
  }
  // Overlap of zero force on the un/reloading line: the plastic deformation.
  double delta_0(double delta_max) const {
    if (elastic) return 0.0;
    return (1.0 - k1 / k2(delta_max)) * delta_max;
  }
  // Overlap at which unloading from delta_max meets the adhesive branch -kc*delta.
  double delta_min(double delta_max) const {
    const double k2v = k2(delta_max);
    return k2v * delta_0(delta_max) / (k2v + kc);
  }

  // History that puts the point (delta, -kc*delta) on the un/reloading line.
  double delta_max_on_adhesive_branch(double delta, double k2_before) const {
    if (update == AdhesiveUpdate::current_k2)
      return std::min(delta_max_star, (k2_before + kc) / (k2_before - k1) * delta);
    // With k2 = k2hat the line through (delta, -kc delta) is linear in delta_max.
    const double linear = (k2hat + kc) / (k2hat - k1) * delta;
    if (linear >= delta_max_star) return delta_max_star;
    // Interpolated regime: slope*dm^2 - slope*delta*dm - (k1 + kc)*delta = 0, positive root.
    const double half = 0.5 * delta;
    return half + std::sqrt(half * half + (k1 + kc) * delta / slope);
  }

  // Hysteretic force (no viscous part) at overlap delta > 0; updates the contact's delta_max.
  double force(double delta, double& delta_max) const {
    if (elastic) return k2hat * delta;
    if (delta > delta_max) delta_max = std::min(delta, delta_max_star);
    const double k2v = k2(delta_max);
    const double f = k2v * delta - (k2v - k1) * delta_max;  // = k2 (delta - delta_0)
    const double f_adhesive = -kc * delta;
    if (f < f_adhesive) {
      delta_max = delta_max_on_adhesive_branch(delta, k2v);
      return f_adhesive;
    }
    return f;
  }

  // Work of the force along virgin loading from overlap a up to b (delta_max <= a <= b): k1*delta
  // up to delta_max*, then the limit branch of slope k2hat.
  double virgin_work(double a, double b) const {
    const double d0_star = (1.0 - k1 / k2hat) * delta_max_star;
    auto limit_work = [&](double lo, double hi) {
      return 0.5 * k2hat * ((hi - d0_star) * (hi - d0_star) - (lo - d0_star) * (lo - d0_star));
    };
    if (b <= delta_max_star) return 0.5 * k1 * (b * b - a * a);
    if (a >= delta_max_star) return limit_work(a, b);
    return 0.5 * k1 * (delta_max_star * delta_max_star - a * a) + limit_work(delta_max_star, b);
  }

  // Energy dissipated in a force evaluation that moved the history from dmax_before to
  // dmax_after at overlap delta, integrated along the law's own path (exact, whatever the step):
  // virgin loading from dmax_before to delta, or a move at fixed overlap (adhesive branch).
  double plastic_dissipation(double delta, double dmax_before, double dmax_after) const {
    if (elastic || dmax_after == dmax_before) return 0.0;
    if (delta > dmax_before)
      return virgin_work(dmax_before, delta) -
             (elastic_energy(delta, dmax_after) - elastic_energy(dmax_before, dmax_before));
    return elastic_energy(delta, dmax_before) - elastic_energy(delta, dmax_after);
  }

  // Potential energy of the contact relative to separation along the current branches: unloading
  // along k2 to delta_min, then along -kc*delta to zero overlap (negative when adhesion wins).
  // With kc = 0 it is (1/2) k2 (delta - delta_0)^2.
  double elastic_energy(double delta, double delta_max) const {
    const double k2v = k2(delta_max), d0 = delta_0(delta_max), dmin = delta_min(delta_max);
    if (delta <= dmin) return -0.5 * kc * delta * delta;
    return 0.5 * k2v * ((delta - d0) * (delta - d0) - (dmin - d0) * (dmin - d0)) - 0.5 * kc * dmin * dmin;
  }
};

// Builds the law of any pair from the pair-independent part, computed once: the force loop needs
// one per contact per step, and this costs one division instead of the constructor's three.
// Bit-identical to LudingPairLaw(params, a12).
struct LudingPairFactory {
  LudingPairLaw base;
  double star_per_a12 = 0;  // delta_max* / a12

  explicit LudingPairFactory(const ContactParams& p) : base(p, 1.0), star_per_a12(base.delta_max_star) {}
  LudingPairLaw operator()(double a12) const {
    LudingPairLaw law = base;
    if (!law.elastic) {
      law.delta_max_star = star_per_a12 * a12;
      law.slope = (law.k2hat - law.k1) / law.delta_max_star;
    }
    return law;
  }
};

}  // namespace mm::sim
