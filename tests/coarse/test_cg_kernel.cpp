// Kernels: normalisation, the width convention (per-axis std), MercuryCG cutoff conversions and
// the closed-form line integrals against numerical quadrature.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "coarse/fields/kernel.hpp"

using namespace mm::coarse;

namespace {

// Composite Gauss-Legendre (5 points per panel) on [a, b].
template <class F>
double quad(F f, double a, double b, int panels = 400) {
  static const double x[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                              0.9061798459386640};
  static const double w[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                              0.2369268850561891, 0.2369268850561891};
  double s = 0.0, h = (b - a) / panels;
  for (int p = 0; p < panels; ++p)
    for (int k = 0; k < 5; ++k) s += w[k] * f(a + h * (p + 0.5 + 0.5 * x[k])) * 0.5 * h;
  return s;
}

// Radial moments int_0^c 4 pi r^2 r^(2m) phi dr.
double radial_moment(const Kernel& k, int m) {
  return quad([&](double r) { return 4 * std::numbers::pi * r * r * std::pow(r, 2 * m) * k.value(r * r); },
              0.0, k.cutoff(), 2000);
}

const KernelType all_types[] = {KernelType::gaussian, KernelType::lucy, KernelType::heaviside};

}  // namespace

TEST(CgKernel, IntegratesToOneAndHasTheRequestedPerAxisStd) {
  for (KernelType t : all_types) {
    const Kernel k = Kernel::with_width(t, 0.7);
    EXPECT_NEAR(radial_moment(k, 0), 1.0, 1e-9) << kernel_name(t);
    // per-axis variance = <r^2>/3
    EXPECT_NEAR(std::sqrt(radial_moment(k, 1) / 3.0), 0.7, 1e-8) << kernel_name(t);
  }
}

TEST(CgKernel, LucyPeakAndMercuryCutoffConversions) {
  const double c = 2.5;
  const Kernel lucy = Kernel::with_mercury_cutoff(KernelType::lucy, c);
  EXPECT_NEAR(lucy.cutoff(), c, 1e-14);
  EXPECT_NEAR(lucy.value(0.0), 105.0 / (16.0 * std::numbers::pi * c * c * c), 1e-14);
  EXPECT_NEAR(lucy.width(), c / std::sqrt(12.0), 1e-14);
  const Kernel heav = Kernel::with_mercury_cutoff(KernelType::heaviside, c);
  EXPECT_NEAR(heav.width(), c / std::sqrt(5.0), 1e-14);
  const Kernel gauss = Kernel::with_mercury_cutoff(KernelType::gaussian, c);
  EXPECT_NEAR(gauss.sigma(), c / 3.0, 1e-14);
  EXPECT_NEAR(gauss.cutoff(), c, 1e-14);
  EXPECT_NEAR(gauss.width() / gauss.sigma(), 0.9580290, 1e-7);
  EXPECT_NEAR(Kernel::truncated_gaussian_std_factor(40.0), 1.0, 1e-15);
}

TEST(CgKernel, GaussianLineIntegralMatchesTheIssueValues) {
  const Kernel g = Kernel::gaussian(0.5, 40.0);  // effectively untruncated
  const Vec3 start(-0.5, 0, 0), l(1, 0, 0);
  EXPECT_NEAR(g.line_integral(Vec3(0, 0, 0) - start, l), 0.4346136291, 1e-9);
  EXPECT_NEAR(g.line_integral(Vec3(0, 0.5, 0) - start, l), 0.2636064912, 1e-9);
  EXPECT_NEAR(g.line_integral(Vec3(0.7, 0.3, -0.2) - start, l), 0.1651180901, 1e-9);
}

TEST(CgKernel, LineIntegralsMatchQuadratureForEveryKernel) {
  const Vec3 l(0.9, -0.4, 0.3);
  const Vec3 points[] = {{0.1, 0.2, 0.0}, {0.45, -0.2, 0.15}, {1.5, 0.3, -0.7}, {-0.8, 0.9, 0.4},
                         {0.9, -0.4, 0.3}, {0.2, 0.0, 1.8}};
  for (KernelType t : all_types) {
    const Kernel k = Kernel::with_width(t, 0.6);
    for (const Vec3& d : points) {
      // Split the quadrature at the points where the segment crosses the cutoff sphere.
      const double ll = l.squaredNorm(), b = d.dot(l), cc = d.squaredNorm() - k.cutoff() * k.cutoff();
      const double disc = b * b - ll * cc;
      double cuts[4] = {0.0, 0.0, 1.0, 1.0};
      if (disc > 0) {
        cuts[1] = std::clamp((b - std::sqrt(disc)) / ll, 0.0, 1.0);
        cuts[2] = std::clamp((b + std::sqrt(disc)) / ll, 0.0, 1.0);
      }
      double expected = 0.0;
      for (int s = 0; s < 3; ++s)
        if (cuts[s + 1] > cuts[s])
          expected += quad([&](double u) { return k.value((d - u * l).squaredNorm()); }, cuts[s], cuts[s + 1]);
      EXPECT_NEAR(k.line_integral(d, l), expected, 1e-8 * std::max(1.0, k.value(0.0)))
          << kernel_name(t) << " at " << d.transpose();
    }
    // A zero-length branch is the point kernel.
    EXPECT_DOUBLE_EQ(k.line_integral(Vec3(0.1, 0.2, 0.3), Vec3::Zero()), k.value(0.14));
  }
}

TEST(CgKernel, LucyLineIntegralOnTheAxisAndThroughTheCentre) {
  // q = 0 exercises the r^3 antiderivative's limit.
  const Kernel k = Kernel::with_mercury_cutoff(KernelType::lucy, 1.0);
  const double expected = quad([&](double u) { return k.value((u - 0.5) * (u - 0.5)); }, 0.0, 1.0);
  EXPECT_NEAR(k.line_integral(Vec3(0.5, 0, 0), Vec3(1, 0, 0)), expected, 1e-12);
}

TEST(CgKernel, RejectsBadNames) {
  EXPECT_THROW(parse_kernel_type("cubic"), std::invalid_argument);
  EXPECT_THROW(Kernel::with_width(KernelType::lucy, -1.0), std::invalid_argument);
  EXPECT_THROW(Kernel::with_width(KernelType::lucy, std::nan("")), std::invalid_argument);
}
