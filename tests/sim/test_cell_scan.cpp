// The neighbour build's inner loop: the AVX-512 scan keeps exactly the members the scalar scan
// keeps, in the same order, for every run length (whole groups of 8 and the masked rest), members
// across a face of the box, indices on both sides of a, and members just inside and just outside
// the cut-off. The build itself is checked against brute force in test_neighbor_list.cpp.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "sim/engine/cell_scan.hpp"

using namespace mm::sim;

namespace {

struct Members {
  std::vector<double> x, y, z, radius;
  std::vector<std::uint32_t> index;
  BinnedMembers view(double L) const {
    return {x.data(), y.data(), z.data(), radius.data(), index.data(), L, 0.5 * L};
  }
};

// n members around q, some across the periodic faces, some exactly at the cut-off distance.
Members members_around(const ScanQuery& q, std::size_t n, double L, std::mt19937& rng) {
  std::uniform_real_distribution<double> offset(-3.0, 3.0), radius(0.5, 1.5);
  std::uniform_int_distribution<std::uint32_t> index(q.a > 20 ? q.a - 20 : 0, q.a + 20);
  Members m;
  for (std::size_t k = 0; k < n; ++k) {
    const double r = radius(rng);
    double x = q.x + offset(rng), y = q.y + offset(rng), z = q.z + offset(rng);
    if (k % 5 == 0) {  // exactly at the cut-off along x (the test is strict: not a neighbour)
      x = q.x + q.reach + r;
      y = q.y;
      z = q.z;
    }
    auto wrap = [L](double c) { return c < 0.0 ? c + L : (c >= L ? c - L : c); };
    m.x.push_back(wrap(x));
    m.y.push_back(wrap(y));
    m.z.push_back(wrap(z));
    m.radius.push_back(r);
    m.index.push_back(index(rng));
  }
  return m;
}

}  // namespace

TEST(CellScan, Avx512KeepsWhatTheScalarScanKeeps) {
  if (!cpu_has_avx512_scan()) GTEST_SKIP() << "this CPU has no AVX-512 F and VL";
  const double L = 20.0;
  std::mt19937 rng(7);
  std::size_t kept_total = 0, members_total = 0;
  // Particles in the middle of the box and next to its faces and corners.
  for (const double c : {10.0, 0.4, 19.7}) {
    for (std::size_t n = 0; n <= 40; ++n) {
      const ScanQuery q{100, c, 10.0 - 0.5 * (c - 10.0), c, 1.2 + 0.3};
      const Members m = members_around(q, n, L, rng);
      // Both start after entries already in the row (m > 0), as in a build.
      std::vector<std::uint32_t> scalar(3 + n + 7, 0), vector(3 + n + 7, 0);
      const std::size_t end_scalar = scan_members_scalar(q, m.view(L), 0, static_cast<std::uint32_t>(n), scalar.data(), 3);
      const std::size_t end_vector = scan_members_avx512(q, m.view(L), 0, static_cast<std::uint32_t>(n), vector.data(), 3);
      ASSERT_EQ(end_scalar, end_vector) << "n = " << n << ", c = " << c;
      for (std::size_t k = 3; k < end_scalar; ++k) EXPECT_EQ(scalar[k], vector[k]) << "n = " << n << ", kept " << k;
      kept_total += end_scalar - 3;
      members_total += n;
    }
  }
  // The cases are not empty: members were kept, and rejected.
  EXPECT_GT(kept_total, members_total / 10);
  EXPECT_LT(kept_total, members_total / 2);
}

TEST(CellScan, ASubrangeScansOnlyItsMembers) {
  if (!cpu_has_avx512_scan()) GTEST_SKIP() << "this CPU has no AVX-512 F and VL";
  const double L = 20.0;
  std::mt19937 rng(11);
  const ScanQuery q{50, 5.0, 5.0, 5.0, 1.5};
  const Members m = members_around(q, 37, L, rng);
  for (std::uint32_t begin = 0; begin < 37; begin += 3) {
    for (std::uint32_t end = begin; end <= 37; end += 5) {
      std::vector<std::uint32_t> scalar(64, 0), vector(64, 0);
      const std::size_t a = scan_members_scalar(q, m.view(L), begin, end, scalar.data(), 0);
      const std::size_t b = scan_members_avx512(q, m.view(L), begin, end, vector.data(), 0);
      ASSERT_EQ(a, b) << begin << ".." << end;
      for (std::size_t k = 0; k < a; ++k) EXPECT_EQ(scalar[k], vector[k]);
    }
  }
}

// A particle's ranges in one call (the build's way) keep what scan_members keeps range after
// range: empty ranges, partial groups, ranges out of order and overlapping, both versions.
TEST(CellScan, RangesInOneCallKeepWhatEachRangeKeeps) {
  const double L = 20.0;
  std::mt19937 rng(13);
  const ScanQuery q{50, 0.6, 5.0, 19.5, 1.5};
  const Members m = members_around(q, 60, L, rng);
  std::uniform_int_distribution<std::uint32_t> bound(0, 60);
  std::size_t kept_total = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int count = 1 + trial % 18;
    std::vector<MemberRange> ranges;
    std::size_t members = 0;
    for (int r = 0; r < count; ++r) {
      std::uint32_t a = bound(rng), b = bound(rng);
      if (r % 4 == 0) b = a;  // empty
      if (a > b) std::swap(a, b);
      ranges.push_back({a, b});
      members += b - a;
    }
    std::vector<std::uint32_t> expected(members + 8, 0), scalar(members + 8, 0), vector(members + 8, 0);
    std::size_t e = 0;
    for (const MemberRange& r : ranges) e = scan_members_scalar(q, m.view(L), r.begin, r.end, expected.data(), e);
    const std::size_t s = scan_ranges_scalar(q, m.view(L), ranges.data(), count, scalar.data(), 0);
    ASSERT_EQ(s, e) << "trial " << trial;
    for (std::size_t k = 0; k < e; ++k) EXPECT_EQ(scalar[k], expected[k]) << "trial " << trial;
    if (cpu_has_avx512_scan()) {
      const std::size_t v = scan_ranges_avx512(q, m.view(L), ranges.data(), count, vector.data(), 0);
      ASSERT_EQ(v, e) << "trial " << trial;
      for (std::size_t k = 0; k < e; ++k) EXPECT_EQ(vector[k], expected[k]) << "trial " << trial;
    }
    kept_total += e;
  }
  EXPECT_GT(kept_total, 200u);  // the ranges held neighbours
}
