// After pass 3 of the batched force loop (sim/engine/history_write): the AVX-512 write leaves the
// list's history exactly as the portable write does (new values in the touching entries, zeros
// in the others, the rest of the list untouched), for every law with history, for blocks of every
// length from 0 to 128 entries at any offset, whatever touches (none, all, at random), with a NaN
// and a negative zero among the values. The whole force loop is checked against the one-pass
// loop in test_contact_batch.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "sim/engine/history_write.hpp"

using namespace mm::sim;

namespace {

constexpr std::size_t kListEntries = 400;

NeighborList random_history(std::mt19937& rng) {
  std::normal_distribution<double> value(0.0, 1.0);
  NeighborList list;
  for (auto* v : {&list.delta_max, &list.xi_x, &list.xi_y, &list.xi_z}) {
    for (std::size_t k = 0; k < kListEntries; ++k) v->push_back(value(rng));
  }
  for (std::size_t k = 0; k < kListEntries; ++k) list.sliding.push_back(static_cast<std::uint8_t>(k % 3 == 0));
  return list;
}

// The block pass 1 would leave for entries [e, e_end) where entry k touches with probability p
// (1 in every entry if p >= 1): contacts' entries, the masks, new values. Returns the contacts.
std::size_t make_block(ContactBatch& b, std::uint32_t e, std::uint32_t e_end, double p, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> value(0.0, 1.0);
  std::size_t n = 0;
  std::memset(b.touching, 0, sizeof b.touching);
  for (std::uint32_t k = e; k < e_end; ++k) {
    const bool touching = u(rng) < p;
    if (touching) {
      b.k[n] = k;
      b.delta_max[n] = value(rng);
      b.xi_x[n] = value(rng);
      b.xi_y[n] = n % 7 == 3 ? -0.0 : value(rng);
      b.xi_z[n] = value(rng);
      b.sliding[n] = n % 5 == 2 ? std::numeric_limits<double>::quiet_NaN() : static_cast<double>(n % 2);
      b.touching[(k - e) / 8] |= static_cast<std::uint8_t>(1u << ((k - e) % 8));
      ++n;
    }
  }
  return n;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

template <bool Friction, bool Plastic>
void expect_same_lists(std::size_t& written) {
  std::mt19937 rng(Friction * 2 + Plastic);
  const NeighborList before = random_history(rng);
  const auto b = std::make_unique<ContactBatch>();
  for (const double p : {0.0, 0.3, 0.6, 1.0}) {
    for (std::uint32_t e : {0u, 5u, 200u}) {
      for (std::uint32_t length = 0; length <= ContactBatch::kEntries; ++length) {
        const std::size_t n = make_block(*b, e, e + length, p, rng);
        NeighborList portable = before, vector = before;
        write_history_portable<Friction, Plastic>(e, e + length, *b, portable);
        write_history_avx512<Friction, Plastic>(e, e + length, *b, vector);
        ASSERT_TRUE(same_bits(portable.delta_max, vector.delta_max)) << e << " + " << length << ", p " << p;
        ASSERT_TRUE(same_bits(portable.xi_x, vector.xi_x)) << e << " + " << length << ", p " << p;
        ASSERT_TRUE(same_bits(portable.xi_y, vector.xi_y)) << e << " + " << length << ", p " << p;
        ASSERT_TRUE(same_bits(portable.xi_z, vector.xi_z)) << e << " + " << length << ", p " << p;
        ASSERT_EQ(portable.sliding, vector.sliding) << e << " + " << length << ", p " << p;
        written += n;
      }
    }
  }
}

}  // namespace

TEST(HistoryWrite, Avx512LeavesTheListAsThePortableWriteDoes) {
  if (!cpu_has_avx512_history_write()) GTEST_SKIP() << "this CPU has no AVX-512 F, VL and BW";
  std::size_t written = 0;
  expect_same_lists<true, true>(written);
  expect_same_lists<true, false>(written);
  expect_same_lists<false, true>(written);
  EXPECT_GT(written, 10000u);
}
