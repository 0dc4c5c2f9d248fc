// Pass 1 of the batched force loop (sim/engine/contact_find): the AVX-512 loop writes exactly the
// block the scalar loop writes (the same contacts in the same order, the same branch vectors
// bit for bit, the same entries out of contact and masks of them), for every variant of the law,
// with and without prefetching, for every run length (whole groups of 8 and the masked rest),
// pairs across the faces of the box, pairs exactly at contact (not touching: the test is strict)
// and a NaN position (touching, as in the one-pass loop). The whole force loop is checked against
// the one-pass loop in test_contact_batch.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "sim/engine/contact_find.hpp"

using namespace mm::sim;

namespace {

constexpr double kL = 16.0;

struct Scene {
  Particles p;
  NeighborList list;
  std::vector<std::uint32_t> row_of;
};

// Particles on a coarse grid of dyadic coordinates (so that some pairs touch exactly), pairs
// drawn among near particles, some across the periodic faces, one particle at NaN.
Scene make_scene(std::size_t particles, std::size_t entries, std::mt19937& rng) {
  Scene s;
  s.p.resize(particles, true);
  std::uniform_int_distribution<int> cell(0, 63);
  std::uniform_int_distribution<int> radius_step(2, 6);
  for (std::size_t i = 0; i < particles; ++i) {
    s.p.x[i] = 0.25 * cell(rng);
    s.p.y[i] = 0.25 * (cell(rng) % 8);  // many pairs close in y and z
    s.p.z[i] = 0.25 * (cell(rng) % 8);
    s.p.radius[i] = 0.125 * radius_step(rng);
  }
  s.p.x[particles / 2] = std::numeric_limits<double>::quiet_NaN();
  // A pair exactly at contact, one across the face x = 0 / L at contact, one across it touching.
  s.p.x[0] = 1.0, s.p.y[0] = s.p.z[0] = 0.5, s.p.radius[0] = 0.5;
  s.p.x[1] = 2.0, s.p.y[1] = s.p.z[1] = 0.5, s.p.radius[1] = 0.5;
  s.p.x[2] = 0.25, s.p.y[2] = s.p.z[2] = 1.0, s.p.radius[2] = 0.25;
  s.p.x[3] = kL - 0.25, s.p.y[3] = s.p.z[3] = 1.0, s.p.radius[3] = 0.25;
  s.p.x[4] = kL - 0.125, s.p.y[4] = s.p.z[4] = 1.0, s.p.radius[4] = 0.25;
  // Particles 5-28 in a row along x, each overlapping the next (for the runs of rows below).
  for (std::size_t r = 5; r <= 28; ++r) {
    s.p.x[r] = 0.5 * static_cast<double>(r), s.p.y[r] = s.p.z[r] = 3.0, s.p.radius[r] = 0.375;
  }
  std::uniform_int_distribution<int> state(0, 1), row_length(0, 6), percent(0, 99), far(9, 30), ahead(1, 40);
  s.list.j.push_back(1), s.row_of.push_back(0);
  s.list.j.push_back(3), s.row_of.push_back(2);
  s.list.j.push_back(4), s.row_of.push_back(2);
  // Rows in order, as in a list: 0-6 entries (half of them 1, so that 8 entries may span 8 or 9
  // rows) and the next row next, sometimes a jump of 9-30 rows (the AVX-512 loop then gathers
  // the rows' values instead of loading them).
  // Then two runs of 8 entries (entries 3-10 and 11-18), one row each and all touching: rows
  // 5-11 and 13 (9 rows apart: too far for one load) and rows 20-27 (8 rows: just near enough).
  for (std::uint32_t r : {5u, 6u, 7u, 8u, 9u, 10u, 11u, 13u, 20u, 21u, 22u, 23u, 24u, 25u, 26u, 27u}) {
    s.row_of.push_back(r);
    s.list.j.push_back(r + 1);
  }
  std::uint32_t i = 30;
  while (s.list.j.size() < entries) {
    const std::uint32_t last = static_cast<std::uint32_t>(particles - 1);
    if (i >= last) break;
    for (int q = percent(rng) < 50 ? 1 : row_length(rng); q > 0 && s.list.j.size() < entries; --q) {
      s.row_of.push_back(i);
      s.list.j.push_back(std::min(last, i + static_cast<std::uint32_t>(ahead(rng))));
    }
    i += percent(rng) < 10 ? static_cast<std::uint32_t>(far(rng)) : 1u;
  }
  for (std::size_t k = 0; k < entries; ++k) s.list.sliding.push_back(static_cast<std::uint8_t>(state(rng)));
  return s;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <bool Friction, bool Plastic, bool Prefetch>
void expect_same_blocks(const Scene& s, std::size_t& contacts_seen, std::size_t& apart_seen) {
  const auto scalar = std::make_unique<ContactBatch>(), vector = std::make_unique<ContactBatch>();
  const std::uint32_t limit = static_cast<std::uint32_t>(s.list.j.size() - (Prefetch ? kPrefetchAhead : 0));
  for (std::uint32_t e = 0; e < 24; e += 3) {
    for (std::uint32_t length = 0; length <= ContactBatch::kEntries && e + length <= limit; ++length) {
      const std::size_t n = find_contacts_scalar<Friction, Plastic, Prefetch>(s.row_of.data(), e, e + length, s.p,
                                                                              s.list, kL, 0.5 * kL, *scalar);
      const std::size_t n_vector = find_contacts_avx512<Friction, Plastic, Prefetch>(
          s.row_of.data(), e, e + length, s.p, s.list, kL, 0.5 * kL, *vector);
      ASSERT_EQ(n, n_vector) << "entries " << e << " + " << length;
      for (std::size_t q = 0; q < n; ++q) {
        ASSERT_EQ(scalar->i[q], vector->i[q]) << q;
        ASSERT_EQ(scalar->j[q], vector->j[q]) << q;
        ASSERT_TRUE(same_bits(scalar->dx[q], vector->dx[q])) << q;
        ASSERT_TRUE(same_bits(scalar->dy[q], vector->dy[q])) << q;
        ASSERT_TRUE(same_bits(scalar->dz[q], vector->dz[q])) << q;
        ASSERT_TRUE(same_bits(scalar->ai[q], vector->ai[q])) << q;
        ASSERT_TRUE(same_bits(scalar->aj[q], vector->aj[q])) << q;
        if constexpr (Friction || Plastic) {
          ASSERT_EQ(scalar->k[q], vector->k[q]) << q;
        }
        if constexpr (Friction) {
          ASSERT_TRUE(same_bits(scalar->sliding_before[q], vector->sliding_before[q])) << q;
        }
      }
      if constexpr (Friction || Plastic) {  // which entries touch, for the history write
        for (std::uint32_t g = 0; g < (length + 7) / 8; ++g) ASSERT_EQ(scalar->touching[g], vector->touching[g]) << g;
        apart_seen += length - n;
      }
      contacts_seen += n;
    }
  }
}

}  // namespace

TEST(ContactFind, Avx512WritesTheScalarLoopsBlock) {
  if (!cpu_has_avx512_find()) GTEST_SKIP() << "this CPU has no AVX-512 F, VL and BW";
  std::mt19937 rng(5);
  const Scene s = make_scene(800, 400, rng);
  ASSERT_EQ(s.list.j.size(), 400u);
  // The first three entries: exactly at contact (apart), across the face x = 0 / L exactly at
  // contact (apart), and across it overlapping (touching, dx = 0.25 - 15.875 + 16): the cases
  // the comparison below is about, as the scalar loop decides them.
  const auto b = std::make_unique<ContactBatch>();
  const std::size_t n = find_contacts_scalar<true, true, false>(s.row_of.data(), 0, 3, s.p, s.list, kL, 0.5 * kL, *b);
  EXPECT_EQ(n, 1u);
  EXPECT_EQ(b->touching[0], 0b100u);  // entries 0 and 1 apart
  EXPECT_EQ(b->k[0], 2u);
  EXPECT_TRUE(same_bits(b->dx[0], 0.375)) << "dx " << b->dx[0];
  std::size_t contacts = 0, out = 0;
  expect_same_blocks<true, true, false>(s, contacts, out);
  expect_same_blocks<true, true, true>(s, contacts, out);
  expect_same_blocks<true, false, false>(s, contacts, out);
  expect_same_blocks<true, false, true>(s, contacts, out);
  expect_same_blocks<false, true, false>(s, contacts, out);
  expect_same_blocks<false, true, true>(s, contacts, out);
  expect_same_blocks<false, false, false>(s, contacts, out);
  expect_same_blocks<false, false, true>(s, contacts, out);
  // Both outcomes were exercised, many times.
  EXPECT_GT(contacts, 5000u);
  EXPECT_GT(out, 5000u);
}
