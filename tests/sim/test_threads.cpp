// OpenMP: the force loop split over threads gives the serial forces up to round-off.
#include <gtest/gtest.h>

#include <omp.h>

#include "sim/engine/initial_packing.hpp"
#include "sim/engine/system.hpp"

using namespace mm::sim;

// 3 threads as well: the first thread's rows can then reach past the second's particles into the
// third's, which the reduction must still collect. Velocities too: each thread closes the step
// with the half kick of its own particles, right after their forces are reduced.
TEST(Threads, TwoAndThreeThreadsGiveTheSerialForcesAndVelocitiesToRoundOff) {
  ParticleSpec spec;
  spec.count = 2500;  // above the threading threshold
  spec.initial_volume_fraction = 0.6;  // dense enough for the threaded loop
  spec.seed = 11;
  ContactParams params;  // Table 1: plastic, frictional
  params.kc_over_k = 5.0;
  constexpr int kCounts = 3;
  std::vector<double> fx[kCounts], vx[kCounts], wz[kCounts];
  std::vector<std::uint32_t> counts[kCounts];
  double pressure[kCounts];
  const int saved = omp_get_max_threads();
  for (int t = 0; t < kCounts; ++t) {
    omp_set_num_threads(t + 1);
    InitialState init = random_packing(spec, true);
    System s(std::move(init.particles), init.box_length, params, 0.0037, 0.3);
    s.set_strain_rate(-1e-3);
    for (int step = 0; step < 100; ++step) s.step(step == 99);
    // dense enough for the threaded loop (kThreadedEntriesPerParticle), or this tests nothing
    ASSERT_EQ(force_loop_threads(s.neighbor_list(), s.particles().size()), t + 1);
    fx[t] = s.particles().fx;
    vx[t] = s.particles().vx;
    wz[t] = s.particles().wz;
    counts[t] = s.contact_counts();
    pressure[t] = s.last_sums().virial.trace();
  }
  omp_set_num_threads(saved);
  const auto worst_relative = [](const std::vector<double>& a, const std::vector<double>& b) {
    double worst = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      worst = std::max(worst, std::abs(a[i] - b[i]));
      scale = std::max(scale, std::abs(a[i]));
    }
    return worst / scale;
  };
  for (int t = 1; t < kCounts; ++t) {
    SCOPED_TRACE(t + 1);
    EXPECT_EQ(counts[0], counts[t]);
    EXPECT_NEAR(pressure[t] / pressure[0], 1.0, 1e-9);
    EXPECT_LT(worst_relative(fx[0], fx[t]), 1e-8);
    EXPECT_LT(worst_relative(vx[0], vx[t]), 1e-8);
    EXPECT_LT(worst_relative(wz[0], wz[t]), 1e-8);
  }
}
