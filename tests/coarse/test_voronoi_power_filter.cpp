// The static filter of the periodic power test (periodic_power_filter.hpp) against CGAL's exact
// predicate: whenever the filter decides, it must give CGAL's answer, on random, nearly degenerate
// and exactly degenerate configurations across the periodic boundary.
#include <gtest/gtest.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Periodic_3_regular_triangulation_traits_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "coarse/voronoi/periodic_power_filter.hpp"

namespace mm::coarse::power {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Gt = CGAL::Periodic_3_regular_triangulation_traits_3<K>;
using WP = Gt::Weighted_point_3;
using Off = Gt::Offset;

struct Counts {
  long decided = 0, undecided = 0, wrong = 0, boundary_decided = 0;
};

// Compares the filter with CGAL's exact (interval + exact fallback) predicate on one configuration.
void check(const Gt& gt, const std::array<WP, 5>& w, const std::array<Off, 5>& o, double L, Counts& n) {
  const double length[3] = {L, L, L};
  const int filter = periodic_power_side_filter(w[0], w[1], w[2], w[3], w[4], o[0], o[1], o[2], o[3], o[4], length);
  const CGAL::Oriented_side exact =
      gt.power_side_of_oriented_power_sphere_3_object()(w[0], w[1], w[2], w[3], w[4], o[0], o[1], o[2], o[3], o[4]);
  if (filter == kPowerSideUndecided) {
    ++n.undecided;
    return;
  }
  ++n.decided;
  if (exact == CGAL::ON_ORIENTED_BOUNDARY) ++n.boundary_decided;
  if (filter != static_cast<int>(exact)) ++n.wrong;
}

TEST(PeriodicPowerFilter, TranslatedDifferenceIsNearlyCorrectlyRounded) {
  // Against long double (64-bit mantissa) on random inputs: within one rounding plus 14 u^2 L.
  std::mt19937_64 rng(3);
  const double L = 33.000000000000014;
  std::uniform_real_distribution<double> x(0.0, L);
  for (int i = 0; i < 200000; ++i) {
    const double a = x(rng), b = x(rng);
    const int m = static_cast<int>(rng() % 7) - 3;
    const long double exact = (static_cast<long double>(a) - b) + static_cast<long double>(m) * L;
    const double d = detail::translated_difference(a, b, m, L);
    if (m == 0) {
      EXPECT_EQ(d, a - b) << "no translation: the plain difference, as FPG assumes";
    }
    const long double u = std::ldexp(1.0L, -53);
    // long double itself rounds `exact` (64-bit mantissa): allow 2^-63 |D| for that.
    EXPECT_LE(std::fabs(d - exact), u * std::fabs(exact) + 14 * u * u * L + std::ldexp(std::fabs(exact), -63))
        << a << " " << b << " " << m;
  }
}

TEST(PeriodicPowerFilter, AgreesWithCgalOnRandomConfigurations) {
  const double L = 32.99104892217416;  // the 5000-sphere benchmark box length
  const Gt gt(Gt::Iso_cuboid_3(0, 0, 0, L, L, L));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Counts n;
  for (int trial = 0; trial < 100000; ++trial) {
    // Five points near a corner of the domain (close neighbours across all three boundaries) or
    // anywhere, with offsets that bring them together.
    std::array<WP, 5> w;
    std::array<Off, 5> o;
    const bool near = trial % 2 == 0;
    for (int k = 0; k < 5; ++k) {
      std::array<double, 3> x;
      std::array<int, 3> off;
      for (int a = 0; a < 3; ++a) {
        if (near) {
          const double y = (unit(rng) - 0.5) * 3.0;  // around the corner at 0
          x[a] = y < 0 ? y + L : y;
          off[a] = y < 0 ? -1 : 0;
          if (x[a] >= L) { x[a] = 0; off[a] = 0; }
        } else {
          x[a] = unit(rng) * L;
          off[a] = static_cast<int>(rng() % 3) - 1;
        }
        if (trial % 7 == 0) off[a] += 1;  // shifts every offset: differences unchanged
        if (trial % 5 == 1) off[a] = a % 2;  // all five offsets equal: the untranslated path
      }
      const double r = 0.5 + unit(rng);
      w[k] = WP(K::Point_3(x[0], x[1], x[2]), r * r);
      o[k] = Off(off[0], off[1], off[2]);
    }
    check(gt, w, o, L, n);
  }
  EXPECT_EQ(n.wrong, 0);
  EXPECT_EQ(n.boundary_decided, 0);
  EXPECT_GT(n.decided, 99000) << "the filter should decide nearly every random configuration";
}

// Five corners of a cube with equal weights, and the same with the fifth weight nudged by one ulp
// up to half its value, placed across the periodic boundary x = L. With dyadic sizes (exact = true)
// every coordinate, wrapped or not, is exact and the corners lie exactly on one power sphere: the
// determinant is 0, tiny or clear. With the benchmark's box length and sizes that are not dyadic,
// wrapping rounds and the configuration is only nearly degenerate, which is where a translation
// rounded the plain way (error ~ u L) would give wrong signs. The filter must step aside or agree.
Counts degenerate_cubes(double L, bool exact, unsigned seed) {
  const Gt gt(Gt::Iso_cuboid_3(0, 0, 0, L, L, L));
  std::mt19937_64 rng(seed);
  Counts n;
  const int corners[8][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  for (int trial = 0; trial < 20000; ++trial) {
    const double h = exact ? 0.25 + static_cast<double>(rng() % 64) / 64.0 : 0.25 + 0.0137 * static_cast<double>(rng() % 64);
    const double c0 = L - 0.5 * h + (exact ? static_cast<double>(rng() % 64) / 1024.0 : 1e-3 * static_cast<double>(rng() % 64));
    std::array<int, 8> pick{0, 1, 2, 3, 4, 5, 6, 7};
    std::shuffle(pick.begin(), pick.end(), rng);
    std::array<WP, 5> w;
    std::array<Off, 5> o;
    for (int k = 0; k < 5; ++k) {
      const int* c = corners[pick[k]];
      std::array<double, 3> x;
      std::array<int, 3> off;
      for (int a = 0; a < 3; ++a) {
        const double y = (a == 0 ? c0 : L - 0.5 * h) + c[a] * h;  // unwrapped coordinate
        off[a] = static_cast<int>(std::floor(y / L));
        x[a] = y - off[a] * L;
        if (x[a] >= L) { x[a] -= L; ++off[a]; }
        if (x[a] < 0) { x[a] += L; --off[a]; }
      }
      double weight = 0.04;
      if (k == 4 && trial % 4 == 1) weight = std::nextafter(weight, trial % 8 == 1 ? 1.0 : 0.0);
      if (k == 4 && trial % 4 >= 2)
        weight *= 1.0 + (trial % 4 == 2 ? 1.0 : -1.0) * std::ldexp(1.0, -1 - static_cast<int>(rng() % 52));
      w[k] = WP(K::Point_3(x[0], x[1], x[2]), weight);
      o[k] = Off(off[0], off[1], off[2]);
    }
    check(gt, w, o, L, n);
  }
  return n;
}

TEST(PeriodicPowerFilter, ExactlyDegenerateConfigurations) {
  const Counts n = degenerate_cubes(10.0, true, 9);
  EXPECT_EQ(n.wrong, 0);
  EXPECT_EQ(n.boundary_decided, 0);
  EXPECT_GT(n.undecided, 5000) << "exactly degenerate cases must reach CGAL's exact predicate";
  EXPECT_GT(n.decided, 5000) << "clearly perturbed cases should be decided by the filter";
}

TEST(PeriodicPowerFilter, NearlyDegenerateConfigurationsAcrossTheBoundary) {
  const Counts n = degenerate_cubes(32.99104892217416, false, 13);
  EXPECT_EQ(n.wrong, 0);
  EXPECT_EQ(n.boundary_decided, 0);
  EXPECT_GT(n.decided, 5000);
}

}  // namespace
}  // namespace mm::coarse::power
