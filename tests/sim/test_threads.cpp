// OpenMP: the force loop split over threads gives the serial forces up to round-off.
#include <gtest/gtest.h>

#include <omp.h>

#include "sim/engine/initial_packing.hpp"
#include "sim/engine/system.hpp"

using namespace mm::sim;

TEST(Threads, TwoThreadsGiveTheSerialForcesToRoundOff) {
  ParticleSpec spec;
  spec.count = 2500;  // above the threading threshold
  spec.initial_volume_fraction = 0.6;  // dense enough for the threaded loop
  spec.seed = 11;
  ContactParams params;  // Table 1: plastic, frictional
  params.kc_over_k = 5.0;
  std::vector<double> fx[2];
  std::vector<std::uint32_t> counts[2];
  double pressure[2];
  const int saved = omp_get_max_threads();
  for (int t = 0; t < 2; ++t) {
    omp_set_num_threads(t + 1);
    InitialState init = random_packing(spec, true);
    System s(std::move(init.particles), init.box_length, params, 0.0037, 0.3);
    s.set_strain_rate(-1e-3);
    for (int step = 0; step < 100; ++step) s.step(step == 99);
    // dense enough for the threaded loop (kThreadedEntriesPerParticle), or this tests nothing
    ASSERT_EQ(force_loop_threads(s.neighbor_list(), s.particles().size()), t + 1);
    fx[t] = s.particles().fx;
    counts[t] = s.contact_counts();
    pressure[t] = s.last_sums().virial.trace();
  }
  omp_set_num_threads(saved);
  EXPECT_EQ(counts[0], counts[1]);
  EXPECT_NEAR(pressure[1] / pressure[0], 1.0, 1e-9);
  double worst = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < fx[0].size(); ++i) {
    worst = std::max(worst, std::abs(fx[0][i] - fx[1][i]));
    scale = std::max(scale, std::abs(fx[0][i]));
  }
  EXPECT_LT(worst, 1e-8 * scale);
}
