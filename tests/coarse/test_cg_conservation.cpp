// Conservation checks that cannot be fudged: grid integrals of the CG sums equal the particle
// (contact) sums for every kernel and both paths; the box average of the grid equals the exact
// box average (1/V) sum f (x) l and (1/V) sum m v v.
#include <gtest/gtest.h>

#include "cg_test_packing.hpp"
#include "coarse/fields/cg_fields.hpp"
#include "coarse/fields/cg_sources.hpp"
#include "coarse/fields/direct_deposit.hpp"
#include "coarse/fields/fft_deposit.hpp"

using namespace mm::coarse;
namespace fs = field_sums;

namespace {

const KernelType all_types[] = {KernelType::gaussian, KernelType::lucy, KernelType::heaviside};

FieldSums compute(const CgSources& src, const Kernel& k, int n, bool fft) {
  FieldSums sums(GridSpec::for_box(src.box, {n, n, n}));
  if (fft) {
    FftConvolver conv(sums.grid);
    conv.set_kernel(k);
    deposit_fft(src, sums, conv);
  } else {
    deposit_direct(k, src, sums);
  }
  return sums;
}

}  // namespace

class CgConservation : public ::testing::TestWithParam<bool> {};

TEST_P(CgConservation, GridIntegralsEqualParticleSums) {
  const bool fft = GetParam();
  const Snapshot snap = test::random_packing(300, 0.6, 7);
  const CgSources src = make_cg_sources(snap);
  ASSERT_GT(src.segment.size(), 200u);
  double mass = 0, vol = 0;
  Vec3 p = Vec3::Zero();
  Eigen::Matrix3d kin = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < snap.particles.size(); ++i) {
    const double m = snap.particles.mass[i], r = snap.particles.radius[i];
    mass += m, vol += 4.0 / 3.0 * M_PI * r * r * r;
    p += m * snap.particles.velocity[i];
    kin += m * snap.particles.velocity[i] * snap.particles.velocity[i].transpose();
  }
  const Eigen::Matrix3d virial = test::contact_virial(snap) * snap.box.volume();
  for (KernelType t : all_types) {
    const FieldSums sums = compute(src, Kernel::with_width(t, 0.8), 24, fft);
    const std::string what = kernel_name(t) + (fft ? " fft" : " direct");
    EXPECT_NEAR(sums.integral(fs::mass) / mass, 1.0, 1e-12) << what;
    EXPECT_NEAR(sums.integral(fs::volume) / vol, 1.0, 1e-12) << what;
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(sums.integral(fs::momentum + a), p[a], 1e-10 * p.norm()) << what;
    for (int e = 0; e < 6; ++e)
      EXPECT_NEAR(sums.integral(fs::kinetic + e), kin(fs::sym_a[e], fs::sym_b[e]), 1e-11 * kin.norm()) << what;
    for (int e = 0; e < 9; ++e)
      EXPECT_NEAR(sums.integral(fs::contact_stress + e), virial(e / 3, e % 3), 1e-11 * virial.norm()) << what;
    EXPECT_NEAR(sums.integral(fs::number), 300.0, 1e-10) << what;
    EXPECT_NEAR(sums.integral(fs::contact_number), 2.0 * src.segment.size(), 1e-9) << what;
  }
}

TEST_P(CgConservation, BoxAverageOfTheGridIsTheExactBoxAverage) {
  const bool fft = GetParam();
  const Snapshot snap = test::random_packing(300, 0.6, 11);
  const CgSources src = make_cg_sources(snap);
  const CgFields exact = form_fields(box_average_sums(src));
  const Eigen::Matrix3d virial = test::contact_virial(snap);
  // The exact box average is (1/V) sum f (x) l.
  for (int e = 0; e < 9; ++e)
    EXPECT_NEAR(exact.get("contact_stress").values[e], virial(e / 3, e % 3), 1e-13 * virial.norm());
  EXPECT_GT((virial - virial.transpose()).norm(), 1e-3 * virial.norm()) << "friction: non-symmetric";
  for (KernelType t : all_types) {
    const FieldSums sums = compute(src, Kernel::with_width(t, 0.9), 20, fft);
    const CgFields mean = form_fields(average_over_axes(sums, {true, true, true}));
    for (const char* name : {"density", "volume_fraction", "momentum", "kinetic_tensor", "contact_stress",
                             "volume_fabric"}) {
      const auto& a = mean.get(name).values;
      const auto& b = exact.get(name).values;
      double scale = 0;
      for (double v : b) scale = std::max(scale, std::abs(v));
      for (std::size_t e = 0; e < a.size(); ++e)
        EXPECT_NEAR(a[e], b[e], 1e-10 * scale) << kernel_name(t) << " " << name << "[" << e << "]";
    }
    // Total stress = contact + kinetic parts of the same box average.
    const auto& st = mean.get("stress").values;
    const auto& kin = exact.get("kinetic_stress").values;
    for (int e = 0; e < 9; ++e)
      EXPECT_NEAR(st[e] - mean.get("kinetic_stress").values[e], virial(e / 3, e % 3), 1e-10 * virial.norm());
    (void)kin;
  }
}

INSTANTIATE_TEST_SUITE_P(Paths, CgConservation, ::testing::Values(false, true),
                         [](const auto& param_info) { return param_info.param ? "fft" : "direct"; });

TEST(CgKernelOnGrid, RawGridSumsOfTheKernelAreOne) {
  // Without the discrete renormalisation, h^3 sum_nodes phi is the grid's quadrature of the
  // kernel. Lucy (C^2 at its cutoff) is within 1e-6 of 1 at h = w/4; a Gaussian cut at 6 s is
  // spectrally accurate (1e-6 at h = w/2); the default Gaussian's cut at 3 s is a jump of 1.1% of
  // the peak, so its quadrature converges slowly (6e-4 at h = w/2), as does the Heaviside ball's.
  // (With the renormalisation, the default, every grid sums to 1 to round-off: tests above.)
  Snapshot s;
  s.source = "one particle";
  s.box.hi = Vec3(10, 10, 10);
  s.particles.position = {Vec3(3.17, 4.71, 5.33)};
  s.particles.radius = {0.5};
  s.particles.mass = {1.0};
  const CgSources src = make_cg_sources(s);
  struct Case { Kernel kernel; int n; double tol; };
  for (const Case& c : {Case{Kernel::with_width(KernelType::lucy, 1.0), 40, 1e-6},
                        Case{Kernel::gaussian(1.0, 6.0), 20, 1e-6},
                        Case{Kernel::with_width(KernelType::gaussian, 1.0), 20, 1e-3},
                        Case{Kernel::with_width(KernelType::heaviside, 1.0), 20, 5e-2}}) {
    FieldSums sums(GridSpec::for_box(s.box, {c.n, c.n, c.n}));
    DepositOptions o;
    o.discrete_normalisation = false;
    deposit_direct(c.kernel, src, sums, o);
    EXPECT_NEAR(sums.integral(fs::mass), 1.0, c.tol) << kernel_name(c.kernel.type()) << " h = " << 10.0 / c.n;
  }
}
