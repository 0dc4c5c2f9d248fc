// The tangential spring-dashpot with its Coulomb limit, driven at constant sliding speed.
#include <gtest/gtest.h>

#include "sim/contact/tangential_spring.hpp"

using namespace mm::sim;

namespace {
TangentialLaw law_for(double mu_s, double mu_d, CoulombNormal normal, double gamma_t = 0.0) {
  ContactParams p;
  p.mu_s = mu_s;
  p.mu_d = mu_d;
  p.kc_over_k = 2.0;
  p.coulomb_normal = normal;
  p.gamma_n = 1000.0;
  p.gammat_over_gamma = gamma_t / 1000.0;
  return TangentialLaw(p);
}
}  // namespace

TEST(CoulombFriction, ShearedContactSticksThenSaturatesAtMuDTimesTheNormalForce) {
  for (CoulombNormal normal : {CoulombNormal::total, CoulombNormal::repulsive}) {
    const TangentialLaw law = law_for(0.5, 0.4, normal);
    const Vec3 n(0, 0, 1), v_t(0.01, 0, 0);
    const double dt = 1e-3, delta = 0.01;
    const double f_n = 800.0;  // hysteretic + viscous normal force on the contact
    const double bound = normal == CoulombNormal::total ? f_n : f_n + law.kc * delta;
    Vec3 xi = Vec3::Zero();
    bool sliding = false;
    bool slipped = false;
    for (int step = 1; step <= 20000; ++step) {
      const TangentialResult r = tangential_force(law, xi, sliding, n, v_t, dt, f_n, delta);
      if (!r.sliding) {
        // stick: elastic spring, force = -kt * (accumulated displacement)
        ASSERT_FALSE(slipped) << "stuck again after slip at constant drive";
        ASSERT_NEAR(r.force.x(), -law.kt * v_t.x() * dt * step, 1e-9 * law.kt);
      } else {
        slipped = true;
        ASSERT_NEAR(r.force.norm(), 0.4 * bound, 1e-9 * bound);
        ASSERT_LT(r.force.x(), 0.0);  // opposes the sliding
        // spring reset on slip: it carries exactly the sliding force
        ASSERT_NEAR(law.kt * xi.norm(), 0.4 * bound, 1e-9 * bound);
      }
    }
    EXPECT_TRUE(slipped);
  }
}

TEST(CoulombFriction, StaticCoefficientSetsTheOnsetOfSliding) {
  const TangentialLaw law = law_for(0.5, 0.5, CoulombNormal::total);
  const Vec3 n(0, 0, 1), v_t(0, 0.02, 0);
  const double dt = 1e-4, f_n = 1000.0;
  Vec3 xi = Vec3::Zero();
  bool sliding = false;
  double last_stick_force = 0.0;
  for (int step = 0; step < 100000; ++step) {
    const TangentialResult r = tangential_force(law, xi, sliding, n, v_t, dt, f_n, 0.0);
    if (r.sliding) break;
    last_stick_force = r.force.norm();
  }
  EXPECT_LE(last_stick_force, 0.5 * f_n);
  EXPECT_GT(last_stick_force, 0.5 * f_n - law.kt * 0.02 * dt * 1.0001);
}

TEST(CoulombFriction, RepulsivePartIgnoresTheAdhesiveForce) {
  const TangentialLaw total = law_for(0.5, 0.5, CoulombNormal::total);
  const TangentialLaw repulsive = law_for(0.5, 0.5, CoulombNormal::repulsive);
  // On the adhesive branch f_n = -kc*delta: |f_n| bounds friction, its repulsive part is zero.
  const double delta = 0.01, f_n = -total.kc * delta;
  EXPECT_DOUBLE_EQ(total.coulomb_normal_force(f_n, delta), total.kc * delta);
  EXPECT_DOUBLE_EQ(repulsive.coulomb_normal_force(f_n, delta), 0.0);
}

TEST(CoulombFriction, SpringStaysInTheTangentPlaneAndKeepsItsLengthAsTheContactRotates) {
  const TangentialLaw law = law_for(10.0, 10.0, CoulombNormal::total);
  Vec3 xi(1e-3, 0, 0);
  bool sliding = false;
  const double len = xi.norm();
  for (int step = 1; step <= 90; ++step) {  // rotate the normal by 90 degrees about y
    const double angle = step * M_PI / 180.0;
    const Vec3 n(-std::sin(angle), 0, std::cos(angle));
    tangential_force(law, xi, sliding, n, Vec3::Zero(), 1e-3, 1e6, 0.01);
    ASSERT_NEAR(xi.dot(n), 0.0, 1e-15);
    ASSERT_NEAR(xi.norm(), len, 1e-15);
  }
  EXPECT_NEAR(xi.z(), len, 1e-5);  // rigidly carried round with the pair
}

TEST(CoulombFriction, TangentialDashpotOpposesTheSlidingVelocity) {
  const TangentialLaw law = law_for(100.0, 100.0, CoulombNormal::total, 200.0);
  Vec3 xi = Vec3::Zero();
  bool sliding = false;
  const Vec3 v_t(0.0, -0.5, 0.0);
  const TangentialResult r = tangential_force(law, xi, sliding, Vec3(1, 0, 0), v_t, 1e-6, 1e6, 0.0);
  EXPECT_NEAR(r.force.y(), 200.0 * 0.5 + law.kt * 0.5e-6, 1e-9);
}
