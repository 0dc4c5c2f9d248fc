// Periodic exactness: the kernel wraps around the box (a particle at a face or corner gives the
// minimum-image kernel at every node, and the same field as its image one box length away);
// translating every particle by a grid vector shifts every field by whole nodes; a random shift
// leaves the box averages unchanged.
#include <gtest/gtest.h>

#include "cg_test_packing.hpp"
#include "coarse/fields/cg_fields.hpp"
#include "coarse/fields/direct_deposit.hpp"
#include "coarse/fields/fft_deposit.hpp"

using namespace mm::coarse;
namespace fs = field_sums;

namespace {

Snapshot one_particle(const Vec3& x) {
  Snapshot s;
  s.source = "one particle";
  s.box.lo = Vec3(-1, 0, 2);
  s.box.hi = Vec3(7, 6, 9);
  s.particles.position = {x};
  s.particles.velocity = {Vec3(1, 2, 3)};
  s.particles.radius = {0.5};
  s.particles.mass = {2.0};
  return s;
}

FieldSums deposit(const Snapshot& s, const Kernel& k, std::array<int, 3> n, bool fft, bool normalise = true) {
  FieldSums sums(GridSpec::for_box(s.box, n));
  const CgSources src = make_cg_sources(s);
  if (fft) {
    FftConvolver c(sums.grid);
    c.set_kernel(k);
    deposit_fft(src, sums, c);
  } else {
    DepositOptions o;
    o.discrete_normalisation = normalise;
    deposit_direct(k, src, sums, o);
  }
  return sums;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

}  // namespace

TEST(CgPeriodic, KernelWrapsAroundFacesAndCorners) {
  const Kernel k = Kernel::with_width(KernelType::lucy, 0.8);
  for (const Vec3& x : {Vec3(-1.0 + 1e-9, 3.0, 5.0), Vec3(6.99, 0.02, 8.97), Vec3(-0.9, 5.95, 2.05)}) {
    const Snapshot s = one_particle(x);
    const FieldSums sums = deposit(s, k, {16, 12, 14}, false, /*normalise=*/false);
    const GridSpec& g = sums.grid;
    for (int kk = 0; kk < g.n[2]; ++kk)
      for (int j = 0; j < g.n[1]; ++j)
        for (int i = 0; i < g.n[0]; ++i) {
          const Vec3 r(g.node(0, i), g.node(1, j), g.node(2, kk));
          const double expected = 2.0 * k.value(s.box.minimum_image(r - x).squaredNorm());
          ASSERT_NEAR(sums.at(g.index(i, j, kk))[fs::mass], expected, 1e-13) << x.transpose();
        }
  }
}

TEST(CgPeriodic, ParticleMovedByABoxLengthGivesTheSameField) {
  for (bool fft : {false, true})
    for (KernelType t : {KernelType::gaussian, KernelType::lucy, KernelType::heaviside}) {
      const Kernel k = Kernel::with_width(t, 0.7);
      const Vec3 x(6.999, 0.001, 8.999);  // a corner
      const FieldSums a = deposit(one_particle(x), k, {16, 12, 14}, fft);
      const double scale = max_abs(a.data);
      for (const Vec3& shift : {Vec3(8, 0, 0), Vec3(-8, 6, 0), Vec3(8, -6, 7)}) {
        const FieldSums b = deposit(one_particle(x + shift), k, {16, 12, 14}, fft);
        for (std::size_t i = 0; i < a.data.size(); ++i)
          ASSERT_NEAR(a.data[i], b.data[i], 1e-10 * scale) << kernel_name(t) << " fft " << fft;
      }
    }
}

TEST(CgPeriodic, GridTranslationShiftsFieldsByOneNode) {
  Snapshot s = test::random_packing(200, 0.55, 21);
  const int n = 20;
  for (bool fft : {false, true}) {
    const Kernel k = Kernel::with_width(KernelType::gaussian, 0.9);
    const FieldSums a = deposit(s, k, {n, n, n}, fft);
    Snapshot moved = s;
    const double h = s.box.lengths()[1] / n;
    for (auto& x : moved.particles.position) x += Vec3(0, h, 2 * h);
    const FieldSums b = deposit(moved, k, {n, n, n}, fft);
    const double scale = max_abs(a.data);
    for (int kk = 0; kk < n; ++kk)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const double* va = a.at(a.grid.index(i, j, kk));
          const double* vb = b.at(b.grid.index(i, (j + 1) % n, (kk + 2) % n));
          for (int c = 0; c < fs::count; ++c) ASSERT_NEAR(va[c], vb[c], 1e-9 * scale) << "fft " << fft;
        }
  }
}

TEST(CgPeriodic, RandomShiftLeavesBoxAveragesUnchanged) {
  Snapshot s = test::random_packing(200, 0.55, 22);
  const Kernel k = Kernel::with_width(KernelType::lucy, 1.0);
  for (bool fft : {false, true}) {
    const FieldSums a = average_over_axes(deposit(s, k, {18, 18, 18}, fft), {true, true, true});
    Snapshot moved = s;
    for (auto& x : moved.particles.position) x += Vec3(0.3141, -2.71828, 1.41421);
    const FieldSums b = average_over_axes(deposit(moved, k, {18, 18, 18}, fft), {true, true, true});
    const double scale = max_abs(a.data);
    for (int c = 0; c < fs::count; ++c) EXPECT_NEAR(a.data[c], b.data[c], 1e-11 * scale) << c;
  }
}
