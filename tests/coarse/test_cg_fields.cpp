// The derived fields: FFT vs direct at h = w/4, the kinetic-stress identity, uniform motion,
// fabric (uniaxial and isotropic), rattlers and C4*, time averaging and profiles.
#include <gtest/gtest.h>

#include <map>

#include "cg_test_packing.hpp"
#include "coarse/fields/cg_fields.hpp"
#include "coarse/fields/cg_run.hpp"
#include "coarse/fields/direct_deposit.hpp"
#include "coarse/fields/fft_deposit.hpp"

using namespace mm::coarse;
namespace fs = field_sums;

namespace {

double rel_l2(const Field& a, const Field& b) {
  double d = 0, n = 0;
  for (std::size_t i = 0; i < a.values.size(); ++i) {
    d += (a.values[i] - b.values[i]) * (a.values[i] - b.values[i]);
    n += b.values[i] * b.values[i];
  }
  return std::sqrt(d / n);
}

FieldSums direct(const Snapshot& s, const Kernel& k, int n, bool normalise = true,
                 RattlerMode r = RattlerMode::none) {
  FieldSums sums(GridSpec::for_box(s.box, {n, n, n}));
  DepositOptions o;
  o.discrete_normalisation = normalise;
  deposit_direct(k, make_cg_sources(s, r), sums, o);
  return sums;
}

}  // namespace

TEST(CgFields, FftMatchesDirectAtQuarterWidthSpacing) {
  // Documented tolerances (docs/coarse-graining.md, measured on 300 particles: 3e-3 / 7e-4 / 7e-2 for the density).
  const Snapshot snap = test::random_packing(120, 0.6, 3);
  const CgSources src = make_cg_sources(snap);
  const double w = 1.2;
  const int n = int(std::lround(snap.box.lengths()[0] / (w / 4)));
  struct Case { KernelType t; double tol; };
  for (const Case c : {Case{KernelType::gaussian, 1e-2}, Case{KernelType::lucy, 5e-3},
                       Case{KernelType::heaviside, 0.2}}) {
    const Kernel k = Kernel::with_width(c.t, w);
    FieldSums d(GridSpec::for_box(snap.box, {n, n, n})), f(d.grid);
    deposit_direct(k, src, d);
    FftConvolver conv(f.grid);
    conv.set_kernel(k);
    deposit_fft(src, f, conv);
    const CgFields fd = form_fields(d), ff = form_fields(f);
    for (const char* name : {"density", "contact_stress", "kinetic_tensor"})
      EXPECT_LT(rel_l2(ff.get(name), fd.get(name)), c.tol) << kernel_name(c.t) << " " << name;
  }
}

TEST(CgFields, KineticStressIsTheFluctuationStressAtEveryNode) {
  // sigma_k(r) = sum m (v - V(r)) (x) (v - V(r)) phi = K - j j / rho, with the exact kernel values.
  const Snapshot s = test::random_packing(120, 0.4, 5);
  const Kernel k = Kernel::with_width(KernelType::lucy, 1.2);
  const CgFields f = form_fields(direct(s, k, 10, /*normalise=*/false));
  const GridSpec& g = f.grid;
  for (std::size_t node : {0ul, 77ul, 345ul, 999ul}) {
    const int i = node % 10, j = (node / 10) % 10, kk = node / 100;
    const Vec3 r(g.node(0, i), g.node(1, j), g.node(2, kk));
    double rho = 0;
    Vec3 mom = Vec3::Zero();
    for (std::size_t p = 0; p < s.particles.size(); ++p) {
      const double phi = k.value(s.box.minimum_image(r - s.particles.position[p]).squaredNorm());
      rho += s.particles.mass[p] * phi;
      mom += s.particles.mass[p] * phi * s.particles.velocity[p];
    }
    ASSERT_GT(rho, 0.0);
    const Vec3 v_field = mom / rho;
    Eigen::Matrix3d sk = Eigen::Matrix3d::Zero();
    for (std::size_t p = 0; p < s.particles.size(); ++p) {
      const double phi = k.value(s.box.minimum_image(r - s.particles.position[p]).squaredNorm());
      const Vec3 dv = s.particles.velocity[p] - v_field;
      sk += s.particles.mass[p] * phi * dv * dv.transpose();
    }
    for (int e = 0; e < 9; ++e)
      EXPECT_NEAR(f.get("kinetic_stress").values[9 * node + e], sk(e / 3, e % 3), 1e-10 * sk.norm());
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(f.get("velocity").values[3 * node + a], v_field[a], 1e-12);
  }
}

TEST(CgFields, UniformMotionHasNoKineticStress) {
  Snapshot s = test::random_packing(150, 0.5, 6);
  for (auto& v : s.particles.velocity) v = Vec3(0.5, -1.0, 2.0);
  const CgFields f = form_fields(direct(s, Kernel::with_width(KernelType::gaussian, 1.0), 12));
  const auto& rho = f.get("density").values;
  for (std::size_t n = 0; n < rho.size(); ++n) {
    if (rho[n] < 1e-6 * 2.0) continue;
    for (int e = 0; e < 9; ++e) ASSERT_NEAR(f.get("kinetic_stress").values[9 * n + e], 0.0, 1e-10);
    ASSERT_NEAR(f.get("velocity").values[3 * n + 2], 2.0, 1e-12);
  }
}

TEST(CgFields, FabricOfChainsAlongZIsUniaxial) {
  // Columns of touching spheres along z: every normal is +-z, F = diag(0, 0, 1), a = 1, Z = 2.
  Snapshot s;
  s.source = "chains";
  s.box.hi = Vec3(6, 6, 9.5);
  Contacts c;
  for (int col = 0; col < 4; ++col)
    for (int k = 0; k < 5; ++k) {
      const int id = col * 5 + k;
      s.particles.id.push_back(id);
      s.particles.position.push_back(Vec3(1.5 + 3 * (col % 2), 1.5 + 3 * (col / 2), 1.9 * k + 0.3));
      s.particles.radius.push_back(1.0);
      s.particles.mass.push_back(1.0);
      c.id_i.push_back(id);
      c.id_j.push_back(col * 5 + (k + 1) % 5);  // the last one touches the first through the face
      c.force.push_back(Vec3(0, 0, -0.1));
    }
  s.contacts = c;
  const CgFields f = form_fields(direct(s, Kernel::with_width(KernelType::lucy, 0.8), 12));
  const auto& z = f.get("contact_stress");
  (void)z;
  std::size_t checked = 0;
  for (std::size_t n = 0; n < f.grid.nodes(); ++n) {
    if (f.get("number_density").values[n] < 1e-6) continue;
    ++checked;
    EXPECT_NEAR(f.get("coordination").values[n], 2.0, 1e-12);
    EXPECT_NEAR(f.get("fabric_anisotropy").values[n], 1.0, 1e-12);
    for (int e = 0; e < 9; ++e) EXPECT_NEAR(f.get("fabric").values[9 * n + e], e == 8 ? 1.0 : 0.0, 1e-12);
  }
  EXPECT_GT(checked, 100u);
  const CgFields box = form_fields(box_average_sums(make_cg_sources(s)));
  EXPECT_NEAR(box.get("fabric").values[8], 1.0, 1e-14);
  EXPECT_NEAR(box.get("volume_fabric").values[8], 20 * 2 * 4.0 / 3.0 * M_PI / s.box.volume(), 1e-14);
  // Contacts through the face: the branch vector is the minimum image (+-1.9 z), so
  // sigma_zz = sum f_z l_z / V = 20 * (-0.1) * (-1.9) / V for every contact.
  EXPECT_NEAR(box.get("contact_stress").values[8], 20 * 0.19 / s.box.volume(), 1e-14);
}

TEST(CgFields, IsotropicPackingHasFabricNearThird) {
  const Snapshot s = test::random_packing(400, 0.7, 8);
  const CgFields box = form_fields(box_average_sums(make_cg_sources(s)));
  const auto& f = box.get("fabric").values;
  for (int e = 0; e < 9; ++e) EXPECT_NEAR(f[e], e % 4 == 0 ? 1.0 / 3.0 : 0.0, 0.03);
  EXPECT_LT(box.get("fabric_anisotropy").values[0], 0.1);
}

TEST(CgFields, RattlersAndC4Star) {
  const Snapshot s = test::random_packing(300, 0.55, 9);
  const auto& c = *s.contacts;
  std::map<std::int64_t, int> count;
  for (std::size_t k = 0; k < c.size(); ++k) ++count[c.id_i[k]], ++count[c.id_j[k]];
  int n4 = 0, m4 = 0, rattlers = 0;
  for (auto id : s.particles.id) {
    const int k = count.count(id) ? count[id] : 0;
    if (k >= 4) ++n4, m4 += k; else ++rattlers;
  }
  const CgSources none = make_cg_sources(s), once = make_cg_sources(s, RattlerMode::once),
                  iter = make_cg_sources(s, RattlerMode::iterative);
  EXPECT_EQ(none.stats.particles_4, std::size_t(n4));
  EXPECT_NEAR(none.stats.coordination_4, double(m4) / n4, 1e-14);
  EXPECT_NEAR(none.stats.coordination, 2.0 * c.size() / 300.0, 1e-14);
  EXPECT_EQ(none.stats.kept_particles, 300u);
  EXPECT_EQ(once.stats.kept_particles, 300u - rattlers);
  EXPECT_LE(iter.stats.kept_particles, once.stats.kept_particles);
  // After iterative removal every kept particle has >= 4 kept contacts.
  for (const auto& q : iter.particle)
    if (q[fs::number] > 0) {
      EXPECT_GE(q[fs::contact_number], 4.0);
    }
  ASSERT_GT(rattlers, 0);
  // The rattler-aware coordination field counts kept particles only: its box average is
  // (sum of kept contact counts) / (kept particles).
  const CgFields b = form_fields(box_average_sums(iter));
  EXPECT_NEAR(b.get("coordination").values[0], 2.0 * iter.stats.kept_contacts / iter.stats.kept_particles, 1e-12);
  // Stress keeps every contact.
  EXPECT_NEAR(form_fields(box_average_sums(iter)).get("contact_stress").values[0],
              test::contact_virial(s)(0, 0), 1e-12 * test::contact_virial(s).norm());
}

TEST(CgFields, TimeAveragingAveragesSumsBeforeFormingVelocityAndKineticStress) {
  Snapshot a = test::random_packing(150, 0.5, 10), b = a;
  for (auto& x : b.particles.position) x += Vec3(0.37, 0.11, -0.5);
  for (auto& v : b.particles.velocity) v = 2.0 * v + Vec3(1, 0, 0);
  const Kernel k = Kernel::with_width(KernelType::gaussian, 1.0);
  FieldSums both = direct(a, k, 10);
  deposit_direct(k, make_cg_sources(b), both);
  ASSERT_EQ(both.frames, 2);
  const FieldSums fa = direct(a, k, 10), fb = direct(b, k, 10);
  const CgFields avg = form_fields(both);
  for (std::size_t n = 0; n < both.grid.nodes(); n += 37) {
    const double* sa = fa.at(n);
    const double* sb = fb.at(n);
    const double rho = 0.5 * (sa[fs::mass] + sb[fs::mass]);
    EXPECT_NEAR(avg.get("density").values[n], rho, 1e-12 * rho);
    const double jx = 0.5 * (sa[fs::momentum] + sb[fs::momentum]);
    EXPECT_NEAR(avg.get("velocity").values[3 * n], jx / rho, 1e-10);
    const double kxx = 0.5 * (sa[fs::kinetic] + sb[fs::kinetic]);
    EXPECT_NEAR(avg.get("kinetic_stress").values[9 * n], kxx - jx * jx / rho, 1e-9 * std::abs(kxx));
  }
}

TEST(CgFields, ProfilesAverageTheGridOverTheOtherDirections) {
  const Snapshot s = test::random_packing(200, 0.5, 12);
  const FieldSums sums = direct(s, Kernel::with_width(KernelType::lucy, 1.0), 14);
  const FieldSums prof = average_over_axes(sums, {false, true, true});
  ASSERT_EQ(prof.grid.n, (std::array<int, 3>{14, 1, 1}));
  for (int i = 0; i < 14; ++i) {
    double mean = 0;
    for (int k = 0; k < 14; ++k)
      for (int j = 0; j < 14; ++j) mean += sums.at(sums.grid.index(i, j, k))[fs::mass] / 196.0;
    EXPECT_NEAR(prof.at(i)[fs::mass], mean, 1e-12 * mean);
  }
  for (int c : {fs::mass, fs::contact_stress, fs::momentum + 1})
    EXPECT_NEAR(prof.integral(c), sums.integral(c), 1e-10 * std::abs(sums.integral(c)));
  const FieldSums plane = average_over_axes(sums, {false, false, true});
  EXPECT_NEAR(plane.integral(fs::mass), sums.integral(fs::mass), 1e-10 * sums.integral(fs::mass));
}

TEST(CgFields, BadSnapshotsGiveClearErrors) {
  Snapshot s = test::random_packing(20, 0.3, 13);
  s.contacts->id_j[3] = 99999;
  EXPECT_THROW(
      try { make_cg_sources(s); } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("unknown particle 99999"), std::string::npos);
        throw;
      },
      std::runtime_error);
  Snapshot t = test::random_packing(20, 0.3, 13);
  t.box.periodic[1] = false;
  EXPECT_THROW(make_cg_sources(t), std::runtime_error);
  Snapshot u = test::random_packing(20, 0.3, 13);
  u.particles.position[2].x() = std::nan("");
  EXPECT_THROW(make_cg_sources(u), std::runtime_error);
  // A kernel wider than the box, or a grid that cannot resolve it.
  const CgSources src = make_cg_sources(test::random_packing(20, 0.3, 13));
  FieldSums coarse(GridSpec::for_box(src.box, {2, 2, 2}));
  EXPECT_THROW(deposit_direct(Kernel::with_width(KernelType::lucy, 0.1), src, coarse), std::invalid_argument);
  EXPECT_THROW(deposit_direct(Kernel::with_width(KernelType::lucy, 100.0), src, coarse), std::invalid_argument);
  // Hostile grid sizes are refused before any allocation.
  EXPECT_THROW(GridSpec::for_box(src.box, {4096, 4096, 4096}), std::invalid_argument);
  EXPECT_THROW(GridSpec::for_box(src.box, {0, 4, 4}), std::invalid_argument);
}

TEST(CgFields, RunCgFftConvolvesOnceForAllFramesExactly) {
  // run_cg sums the frames' CIC deposits and convolves once; by linearity that equals convolving
  // every frame, which is what deposit_fft does.
  Snapshot a = test::random_packing(150, 0.5, 14), b = a;
  for (auto& x : b.particles.position) x += Vec3(0.2, 0.7, -0.4);
  for (auto& f : b.contacts->force) f *= 2.0;
  const std::vector<Snapshot> frames{a, b};
  CgRunOptions o;
  o.kernel = KernelType::lucy;
  o.width = 1.0;
  o.grid = {16, 16, 16};
  o.method = CgMethod::fft;
  const CgRunResult r = run_cg(o, 2, [&](std::size_t f) { return frames[f]; }, "two frames");
  EXPECT_EQ(r.method, "fft");
  EXPECT_EQ(r.fields.frames, 2);
  FieldSums manual(GridSpec::for_box(a.box, o.grid));
  FftConvolver conv(manual.grid);
  conv.set_kernel(Kernel::with_width(KernelType::lucy, 1.0));
  for (const auto& s : frames) deposit_fft(make_cg_sources(s), manual, conv);
  const CgFields m = form_fields(manual);
  for (const char* name : {"density", "contact_stress", "kinetic_stress", "fabric"})
    EXPECT_LT(rel_l2(r.fields.get(name), m.get(name)), 1e-12) << name;
  // And the box average printed by the CLI is the exact one.
  const Eigen::Matrix3d v = 0.5 * (test::contact_virial(a) + test::contact_virial(b));
  for (int e = 0; e < 9; ++e)
    EXPECT_NEAR(r.box_average.get("contact_stress").values[e], v(e / 3, e % 3), 1e-13 * v.norm());
}

TEST(CgFields, AutoMethodFollowsTheDocumentedRule) {
  Box b;
  b.hi = Vec3(33, 33, 33);
  const Kernel g = Kernel::with_width(KernelType::gaussian, 1.0);
  // h = w: the FFT error (~2%) is too large: direct.
  EXPECT_EQ(pick_method(g, GridSpec::for_box(b, {32, 32, 32}), 5000, 15000), CgMethod::direct);
  // h = w/2 on the dense packing: the direct path's (c/h)^3 nodes per particle cost more.
  EXPECT_EQ(pick_method(g, GridSpec::for_box(b, {66, 66, 66}), 5000, 15000), CgMethod::fft);
  // A few particles on a fine grid: direct is cheaper than transforming 34 components.
  EXPECT_EQ(pick_method(g, GridSpec::for_box(b, {128, 128, 128}), 3, 0), CgMethod::direct);
  // Heaviside: the FFT's CIC smoothing of the jump (5-10% error): always direct.
  EXPECT_EQ(pick_method(Kernel::with_width(KernelType::heaviside, 1.0), GridSpec::for_box(b, {128, 128, 128}),
                        5000, 15000), CgMethod::direct);
}
