// The closing half kick of a step is left to the next step's drift unless the state is looked at
// first (System::particles(), the energies, a checkpoint). Looking must change no bit: a run
// whose velocities are read after every step, one read at irregular steps and one read only at
// the end follow the same trajectory, on one thread and on two, through rebuilds and sorts.
#include <gtest/gtest.h>

#include <cmath>
#include <omp.h>
#include <vector>

#include "sim/engine/initial_packing.hpp"
#include "random_state.hpp"
#include "sim/engine/system.hpp"

using namespace mm::sim;
using mm::sim::test::random_state;

namespace {

struct Seen {
  std::vector<double> x, vx, wz, fx, tz;
  double kinetic = 0.0, rotational = 0.0;
  std::size_t builds = 0;
  std::int64_t sorts = 0;
};

// 200 steps of a squeezed frictional, plastic, adhesive packing; look(step) says when the run
// reads its velocities between steps.
template <typename Look>
Seen run(int threads, Look look) {
  ContactParams params;  // Table 1: plastic, frictional
  params.kc_over_k = 5.0;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  InitialState init = random_state(2500, 0.6, 21);  // 2500: above the threading threshold
  System s(std::move(init.particles), init.box_length, params, 0.0037, 0.1, 40, 0.5);
  s.set_strain_rate(-1e-3);
  double sink = 0.0;
  for (int step = 0; step < 200; ++step) {
    s.step(step % 50 == 49);
    if (look(step)) sink += s.particles().vx[0] + s.kinetic_energy();
  }
  EXPECT_TRUE(std::isfinite(sink));
  Seen seen;
  seen.kinetic = s.kinetic_energy();
  seen.rotational = s.rotational_energy();
  const Particles& p = s.particles();
  seen.x = p.x;
  seen.vx = p.vx;
  seen.wz = p.wz;
  seen.fx = p.fx;
  seen.tz = p.tz;
  seen.builds = s.neighbor_list().builds();
  seen.sorts = s.spatial_sorts();
  omp_set_num_threads(saved);
  return seen;
}

}  // namespace

TEST(DeferredKick, LookingAtTheVelocitiesChangesNoBit) {
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    const Seen at_end = run(threads, [](int) { return false; });
    const Seen every = run(threads, [](int) { return true; });
    const Seen irregular = run(threads, [](int step) { return step % 7 == 3 || step % 11 == 0; });
    ASSERT_GT(at_end.builds, 5u);  // rebuilt and sorted along the way, or this tests less
    EXPECT_GT(at_end.sorts, 1);
    for (const Seen* other : {&every, &irregular}) {
      EXPECT_EQ(other->builds, at_end.builds);
      EXPECT_EQ(other->x, at_end.x);
      EXPECT_EQ(other->vx, at_end.vx);
      EXPECT_EQ(other->wz, at_end.wz);
      EXPECT_EQ(other->fx, at_end.fx);
      EXPECT_EQ(other->tz, at_end.tz);
      EXPECT_EQ(other->kinetic, at_end.kinetic);
      EXPECT_EQ(other->rotational, at_end.rotational);
    }
  }
}

// What a look returns is the end of the step: the half kick closed, v(t) = v(t - dt/2) + dt/2
// f(t)/m, not the half-step velocity the forces were taken with. Reading it twice gives it twice
// (the kick is closed once).
TEST(DeferredKick, ALookSeesTheFullStepVelocityOnce) {
  ContactParams params;
  params.mu_s = params.mu_d = 0.0;  // frictionless: no spin
  ParticleSpec spec;
  spec.count = 300;
  spec.initial_volume_fraction = 0.62;
  spec.seed = 5;
  InitialState init = random_packing(spec, false);
  System s(std::move(init.particles), init.box_length, params, 0.0037, 0.1);
  for (int step = 0; step < 20; ++step) s.step();
  const std::vector<double> v_full = s.particles().vx;
  const std::vector<double> f = s.particles().fx;
  const std::vector<double> inv_mass = s.particles().inv_mass;
  EXPECT_EQ(s.particles().vx, v_full);  // a second look kicks nothing more
  // One more step: its drift starts from v_full, so v_half(next) = v_full + dt/2 f/m, and the
  // next look adds dt/2 f_next/m. Check the first half against the drift's own output, the drag.
  s.step();
  const Particles& p = s.particles();
  std::size_t moving = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double k = 0.5 * s.dt() * inv_mass[i];
    const double v_half = v_full[i] + k * f[i];
    EXPECT_EQ(p.vx[i], v_half + k * p.fx[i]) << i;
    if (v_half != v_full[i]) ++moving;
  }
  EXPECT_GT(moving, p.size() / 2);  // the forces were not all zero
}
