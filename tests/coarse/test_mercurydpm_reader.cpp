// MercuryDPM .data + .fstat + .restart, on files written by MercuryDPM itself
// (/work/shared/peers/mercurydpm, gzip'd copies in tests/data/mercurydpm).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "coarse/fields/box_average.hpp"
#include "coarse/io/mercury.hpp"
#include "coarse/io/trajectory_reader.hpp"
#include "dump_fixtures.hpp"

namespace mm::coarse {
namespace {

using test::data;

std::vector<Snapshot> smoke(io::MercuryReport* rep = nullptr) {
  return io::read_mercury(data("mercurydpm/smoke.data.gz"), {}, rep);
}

TEST(MercuryReader, DetectsAndFindsCompanions) {
  EXPECT_EQ(io::detect_format(data("mercurydpm/smoke.data.gz")), io::DumpFormat::mercurydpm);
  EXPECT_EQ(io::detect_format(data("mercurydpm/smoke.fstat.gz")), io::DumpFormat::mercurydpm);
  io::MercuryReport rep;
  const auto s = smoke(&rep);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_NE(rep.fstat.find("smoke.fstat"), std::string::npos);
  EXPECT_NE(rep.restart.find("smoke.restart"), std::string::npos);
  EXPECT_EQ(rep.wall_contacts, 0u);
  EXPECT_EQ(rep.unpaired, 0u);
  // the same through the common entry point, given the .fstat
  const auto t = io::read_trajectory(data("mercurydpm/smoke.fstat.gz"), {});
  EXPECT_EQ(t.size(), 4u);
}

TEST(MercuryReader, RestartGivesPeriodicityDensityAndStep) {
  const auto r = io::read_mercury_restart(data("mercurydpm/smoke.restart.gz"));
  EXPECT_EQ(r.species_density, std::vector<double>{2000.0});
  EXPECT_TRUE(r.box.periodic[0] && r.box.periodic[1] && r.box.periodic[2]);  // StressStrainControlBoundary
  EXPECT_DOUBLE_EQ(r.time_step, 0.0037);
  const auto s = smoke();
  EXPECT_EQ(s[1].step, 2000);
  EXPECT_EQ(s[2].step, 4000);
  EXPECT_DOUBLE_EQ(s[2].box.lo.x(), 2.506860966);
}

TEST(MercuryReader, KineticEnergyEqualsTheEneFile) {
  // mass = density 4/3 pi r^3 and the velocity columns: 1/2 sum m v^2 = traKineticEnergy
  const auto s = smoke();
  const auto ene = test::read_table(data("mercurydpm/smoke.ene"));  // header line is text: skipped below
  std::vector<std::vector<double>> rows;
  for (const auto& r : ene)
    if (r.size() == 9) rows.push_back(r);
  ASSERT_EQ(rows.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    double e = 0;
    for (std::size_t i = 0; i < s[k].particles.size(); ++i)
      e += 0.5 * s[k].particles.mass[i] * s[k].particles.velocity[i].squaredNorm();
    EXPECT_NEAR(e, rows[k][2], 1e-6 * std::max(1.0, rows[k][2])) << "t = " << rows[k][0];
  }
}

TEST(MercuryReader, FstatNormalPointsFromJToIAndOverlapMatchesPositions) {
  const auto s = smoke();
  const Snapshot& snap = s[2];  // t = 14.8, dense
  ASSERT_TRUE(snap.contacts);
  const Contacts& c = *snap.contacts;
  std::unordered_map<std::int64_t, std::size_t> idx;
  for (std::size_t k = 0; k < snap.particles.size(); ++k) idx[snap.particles.id[k]] = k;
  double repulsion = 0.0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const std::size_t i = idx[c.id_i[k]], j = idx[c.id_j[k]];
    const Vec3 l = snap.box.minimum_image(snap.particles.position[i] - snap.particles.position[j]);
    const double gap = l.norm() - (snap.particles.radius[i] + snap.particles.radius[j] - c.overlap[k]);
    EXPECT_LT(std::abs(gap), 1e-7);
    // the normal force lies along l = x_i - x_j; its sign is that of fn (negative while damping
    // pulls a separating pair), so the sum of f . l is dominated by repulsion
    EXPECT_LT(c.force_normal[k].cross(l).norm(), 1e-6 * c.force_normal[k].norm() * l.norm() + 1e-9);
    repulsion += c.force[k].dot(l);
  }
  EXPECT_GT(repulsion, 0.0);
}

TEST(MercuryReader, ContactPressureAgreesWithThePressureMeasuredInTheRun) {
  // smoke.pressure.txt: step time phase nu L P_static ... P_kin Z_brute ...; rows of steps 2000 and
  // 4000 are the snapshots t = 7.4 and 14.8 (written at the start of the step: sub-percent).
  const auto s = smoke();
  const auto table = test::read_table(data("mercurydpm/smoke.pressure.txt"));
  for (const auto& row : table) {
    const auto step = static_cast<std::int64_t>(row[0]);
    if (step != 2000 && step != 4000) continue;
    const Snapshot& snap = step == 2000 ? s[1] : s[2];
    const BoxAverage b = box_average(snap);
    const double p = b.contact_stress.trace() / 3.0;
    EXPECT_NEAR(p / row[5], 1.0, 3e-3) << "step " << step << " ours " << p << " run " << row[5];
    EXPECT_NEAR(b.kinetic_stress.trace() / 3.0 / row[7], 1.0, 3e-3);
    EXPECT_NEAR(b.volume_fraction, row[3], 5e-4);
    EXPECT_NEAR(b.coordination, row[8], 2.0 * 2 / 500.0 + 1e-12);  // within one contact
  }
}

}  // namespace
}  // namespace mm::coarse
