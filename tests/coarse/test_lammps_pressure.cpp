// The box-averaged stress of a LAMMPS atom dump + its pair/local contact dump equals LAMMPS's own
// pressure tensor (thermo pxx..pyz, and compute pressure NULL virial) on a dense frictional
// packing written by Debian's lmp (tests/data/lammps/packing.in).
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "coarse/fields/box_average.hpp"
#include "coarse/io/lammps_dump.hpp"
#include "coarse/io/trajectory_reader.hpp"
#include "dump_fixtures.hpp"

namespace mm::coarse {
namespace {

using test::data;

std::vector<Snapshot> packing() {
  io::ReadOptions o;
  o.contacts = data("lammps/contacts.dump");
  o.contact_columns = "lammps-granular";
  return io::read_trajectory(data("lammps/atoms.dump"), o);
}

void expect_tensor_near(const std::array<double, 6>& ours, const std::vector<double>& ref, std::size_t first, double rel) {
  for (int k = 0; k < 6; ++k) {
    const double r = ref[first + k];
    EXPECT_NEAR(ours[k], r, rel * std::abs(r)) << "component " << k;
  }
}

TEST(LammpsPressure, VirialOnlyMatchesComputePressureNullVirial) {
  const auto snaps = packing();
  const auto ref = test::read_table(data("lammps/pressure.txt"));
  ASSERT_EQ(snaps.size(), 2u);
  ASSERT_EQ(ref.size(), 2u);
  for (std::size_t k = 0; k < snaps.size(); ++k) {
    EXPECT_EQ(snaps[k].step, static_cast<std::int64_t>(ref[k][0]));
    EXPECT_NEAR(snaps[k].box.volume(), ref[k][13], 1e-12 * ref[k][13]);
    const BoxAverage b = box_average(snaps[k]);
    EXPECT_GT(b.contacts, 600u);
    EXPECT_GT(b.volume_fraction, 0.6);
    expect_tensor_near(test::lammps_order(b.contact_stress), ref[k], 7, 1e-6);
  }
}

TEST(LammpsPressure, KineticPlusVirialMatchesThermoPressureWithoutMeanVelocityRemoval) {
  const auto snaps = packing();
  const auto ref = test::read_table(data("lammps/pressure.txt"));
  for (std::size_t k = 0; k < snaps.size(); ++k) {
    const BoxAverage lammps_like = box_average(snaps[k], {.subtract_mean_velocity = false});
    expect_tensor_near(test::lammps_order(lammps_like.stress), ref[k], 1, 1e-6);
    // the kinetic part alone (thermo minus virial-only) to the round-off of the difference
    for (int c = 0; c < 6; ++c)
      EXPECT_NEAR(test::lammps_order(lammps_like.kinetic_stress)[c], ref[k][1 + c] - ref[k][7 + c], 1e-9 * ref[k][1]);
    // our fluctuation definition differs by M u u^T / V exactly
    const Particles& p = snaps[k].particles;
    double M = 0;
    Vec3 mom = Vec3::Zero();
    for (std::size_t i = 0; i < p.size(); ++i) { M += p.mass[i]; mom += p.mass[i] * p.velocity[i]; }
    const Vec3 u = mom / M;
    const BoxAverage ours = box_average(snaps[k]);
    const Eigen::Matrix3d diff = lammps_like.kinetic_stress - ours.kinetic_stress;
    EXPECT_LT((diff - M * u * u.transpose() / snaps[k].box.volume()).norm(), 1e-12 * lammps_like.kinetic_stress.norm());
  }
}

TEST(LammpsPressure, OffDiagonalOrientationIsLammpsLxFy) {
  // Frictional contacts make sum f (x) l asymmetric; LAMMPS's pxy is sum l_x f_y, our (1,0).
  const auto snaps = packing();
  const auto ref = test::read_table(data("lammps/pressure.txt"));
  const BoxAverage b = box_average(snaps[0]);
  const Eigen::Matrix3d& s = b.contact_stress;
  EXPECT_GT(std::abs(s(0, 1) - s(1, 0)), 1e-5 * std::abs(ref[0][10]));  // would fail the 1e-6 check
  EXPECT_NEAR(s(1, 0), ref[0][10], 1e-6 * std::abs(ref[0][10]));
}

TEST(LammpsPressure, ContactsPerAtomMatchComputeContactAtom) {
  const auto snaps = packing();
  const auto frames = io::read_lammps_frames(data("lammps/atoms.dump"));
  ASSERT_EQ(frames.size(), snaps.size());
  for (std::size_t k = 0; k < snaps.size(); ++k) {
    std::map<std::int64_t, int> ours;
    for (std::size_t c = 0; c < snaps[k].contacts->size(); ++c) {
      ++ours[snaps[k].contacts->id_i[c]];
      ++ours[snaps[k].contacts->id_j[c]];
    }
    const int cid = frames[k].column("id"), ccnt = frames[k].column("c_cnt");
    ASSERT_GE(ccnt, 0);
    int total = 0;
    for (std::size_t r = 0; r < frames[k].rows; ++r) {
      const auto id = static_cast<std::int64_t>(frames[k].at(r, cid));
      const int lammps = static_cast<int>(frames[k].at(r, ccnt));
      EXPECT_EQ(ours[id], lammps) << "atom " << id << " step " << frames[k].step;
      total += lammps;
    }
    EXPECT_EQ(static_cast<std::size_t>(total), 2 * snaps[k].contacts->size());
  }
}

TEST(LammpsPressure, PairGranularUsesTheSameLocalLayout) {
  // pair_style granular (hooke, damping velocity, linear_history: peers/lammps/bench.in's
  // physics) writes pair/local fx fy fz = normal and p1 p2 p3 = tangential force, like
  // gran/hooke/history (tests/data/lammps/granular.in).
  io::ReadOptions o;
  o.contacts = data("lammps/granular_contacts.dump");
  const auto snaps = io::read_trajectory(data("lammps/granular_atoms.dump"), o);
  const auto ref = test::read_table(data("lammps/granular_pressure.txt"));
  ASSERT_EQ(snaps.size(), 1u);
  ASSERT_EQ(ref.size(), 1u);
  const BoxAverage b = box_average(snaps[0], {.subtract_mean_velocity = false});
  expect_tensor_near(test::lammps_order(b.contact_stress), ref[0], 7, 1e-6);
  expect_tensor_near(test::lammps_order(b.stress), ref[0], 1, 1e-6);
}

}  // namespace
}  // namespace mm::coarse
