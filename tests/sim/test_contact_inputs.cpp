// Between passes 1 and 2 of the batched force loop (sim/engine/contact_inputs): the AVX-512 copy
// writes exactly what the portable copy writes, for every variant of the law, on blocks whose
// contacts lie within the 16-wide window (two loads and a permute), beyond it (a gather), near
// the arrays' ends, and padded as pad_to_lanes pads them. The whole force loop is checked
// against the one-pass loop in test_contact_batch.cpp.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include "sim/engine/contact_inputs.hpp"

using namespace mm::sim;

namespace {

struct Arrays {
  std::vector<double> vx, vy, vz, wx, wy, wz, delta_max, xi_x, xi_y, xi_z;
  ContactInputs view() const {
    return {vx.data(),        vy.data(),   vz.data(),   wx.data(),   wy.data(), wz.data(),
            delta_max.data(), xi_x.data(), xi_y.data(), xi_z.data(), vx.size(), delta_max.size()};
  }
};

Arrays random_arrays(std::size_t particles, std::size_t entries, std::mt19937& rng) {
  std::normal_distribution<double> value(0.0, 1.0);
  Arrays a;
  for (auto* v : {&a.vx, &a.vy, &a.vz, &a.wx, &a.wy, &a.wz}) {
    for (std::size_t i = 0; i < particles; ++i) v->push_back(value(rng));
  }
  for (auto* v : {&a.delta_max, &a.xi_x, &a.xi_y, &a.xi_z}) {
    for (std::size_t k = 0; k < entries; ++k) v->push_back(value(rng));
  }
  return a;
}

// n contacts in list order (i and k do not decrease), steps drawn from `step`, starting at
// `start`, padded to a multiple of 8 with the last contact's i and k.
std::size_t fill_block(ContactBatch& b, std::size_t n, std::uint64_t start_i, std::uint64_t start_k, int max_step,
                       std::mt19937& rng) {
  std::uniform_int_distribution<int> step(0, max_step);
  std::uint64_t i = start_i, k = start_k;
  for (std::size_t q = 0; q < n; ++q) {
    b.i[q] = i;
    b.k[q] = k;
    i += static_cast<std::uint64_t>(step(rng));
    k += 1 + static_cast<std::uint64_t>(step(rng));
  }
  const std::size_t padded = (n + 7) & ~std::size_t{7};
  for (std::size_t q = n; q < padded; ++q) {
    b.i[q] = n > 0 ? b.i[n - 1] : 0;
    b.k[q] = n > 0 ? b.k[n - 1] : 0;
  }
  return padded;
}

bool same(const double* a, const double* b, std::size_t n) { return std::memcmp(a, b, n * sizeof(double)) == 0; }

template <bool Friction, bool Plastic>
void expect_same_copies(std::size_t& window_groups, std::size_t& gathered_groups) {
  const std::size_t particles = 300, entries = 900;
  std::mt19937 rng(Friction * 2 + Plastic);
  const Arrays arrays = random_arrays(particles, entries, rng);
  const ContactInputs in = arrays.view();
  const auto portable = std::make_unique<ContactBatch>(), vector = std::make_unique<ContactBatch>();
  for (int max_step : {0, 1, 2, 4, 9}) {
    for (std::size_t n = 0; n <= ContactBatch::kEntries; n += 5) {
      // from the start of the arrays, and ending near their ends (the window must not reach past them)
      const std::uint64_t reach_i = n * static_cast<std::uint64_t>(max_step), reach_k = n * (1u + max_step);
      for (const bool at_end : {false, true}) {
        if (at_end && (reach_i + 1 >= particles || reach_k + 1 >= entries)) continue;
        const std::uint64_t i0 = at_end ? particles - 1 - reach_i : 0, k0 = at_end ? entries - 1 - reach_k : 0;
        if (i0 + reach_i >= particles || k0 + reach_k >= entries) continue;
        std::mt19937 same_draws(static_cast<unsigned>(n * 31 + max_step));
        const std::size_t lanes = fill_block(*portable, n, i0, k0, max_step, same_draws);
        std::memcpy(vector->i, portable->i, sizeof portable->i);
        std::memcpy(vector->k, portable->k, sizeof portable->k);
        copy_contact_inputs_portable<Friction, Plastic>(lanes, in, *portable);
        copy_contact_inputs_avx512<Friction, Plastic>(lanes, in, *vector);
        ASSERT_TRUE(same(portable->tj_x, vector->tj_x, lanes)) << n << " contacts, steps to " << max_step;
        ASSERT_TRUE(same(portable->tj_y, vector->tj_y, lanes));
        ASSERT_TRUE(same(portable->tj_z, vector->tj_z, lanes));
        if constexpr (Friction) {
          ASSERT_TRUE(same(portable->ti_x, vector->ti_x, lanes));
          ASSERT_TRUE(same(portable->ti_y, vector->ti_y, lanes));
          ASSERT_TRUE(same(portable->ti_z, vector->ti_z, lanes));
          ASSERT_TRUE(same(portable->xi_x, vector->xi_x, lanes));
          ASSERT_TRUE(same(portable->xi_y, vector->xi_y, lanes));
          ASSERT_TRUE(same(portable->xi_z, vector->xi_z, lanes));
        }
        if constexpr (Plastic) {
          ASSERT_TRUE(same(portable->delta_max, vector->delta_max, lanes));
        }
        for (std::size_t q = 0; q < lanes; q += 8) {
          const bool window = portable->k[q + 7] - portable->k[q] < 16 && portable->k[q] + 16 <= entries;
          (window ? window_groups : gathered_groups) += 1;
        }
      }
    }
  }
}

}  // namespace

TEST(ContactInputs, Avx512CopiesWhatThePortableLoopCopies) {
  if (!cpu_has_avx512_inputs()) GTEST_SKIP() << "this CPU has no AVX-512 F";
  std::size_t window = 0, gathered = 0;
  expect_same_copies<true, true>(window, gathered);
  expect_same_copies<true, false>(window, gathered);
  expect_same_copies<false, true>(window, gathered);
  expect_same_copies<false, false>(window, gathered);
  // Both ways of reading were exercised, many times.
  EXPECT_GT(window, 100u);
  EXPECT_GT(gathered, 100u);
}
