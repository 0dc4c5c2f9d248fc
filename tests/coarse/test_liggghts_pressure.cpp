// LIGGGHTS dump custom + compute pair/gran/local (all keywords), written by Debian's liggghts
// (tests/data/liggghts/packing.in): the box-averaged stress equals minus the sum of LIGGGHTS's
// compute stress/atom (kinetic + pair) over the volume, to the 6 digits of its %g dumps.
#include <gtest/gtest.h>

#include <cmath>
#include <unordered_map>

#include "coarse/fields/box_average.hpp"
#include "coarse/io/lammps_dump.hpp"
#include "coarse/io/lammps_local.hpp"
#include "coarse/io/trajectory_reader.hpp"
#include "dump_fixtures.hpp"

namespace mm::coarse {
namespace {

using test::data;

std::vector<Snapshot> packing() {
  io::ReadOptions o;
  o.format = io::DumpFormat::liggghts;
  o.contacts = data("liggghts/contacts.dump.gz");
  return io::read_trajectory(data("liggghts/atoms.dump"), o);
}

TEST(LiggghtsPressure, StressMatchesSumOfStressAtom) {
  const auto snaps = packing();
  const auto ref = test::read_table(data("liggghts/stress.txt"));
  ASSERT_EQ(snaps.size(), 2u);
  ASSERT_EQ(ref.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(snaps[k].step, static_cast<std::int64_t>(ref[k][0]));
    // LIGGGHTS writes box bounds with 6 digits: the volume is good to ~1e-5
    EXPECT_NEAR(snaps[k].box.volume(), ref[k][7], 2e-5 * ref[k][7]);
    const BoxAverage b = box_average(snaps[k], {.subtract_mean_velocity = false});
    const auto ours = test::lammps_order(b.stress);
    const double scale = std::abs(ref[k][1]);
    for (int c = 0; c < 6; ++c) {
      const double lig = -ref[k][1 + c] / snaps[k].box.volume();
      EXPECT_NEAR(ours[c], lig, 1e-4 * scale / snaps[k].box.volume()) << "component " << c;
    }
  }
}

TEST(LiggghtsReader, FixedColumnOrderAndConsistentParts) {
  const auto frames = io::read_lammps_frames(data("liggghts/contacts.dump.gz"));
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].columns.size(), 32u);
  const io::ContactColumns c = io::resolve_contact_columns("liggghts", frames[0]);
  EXPECT_EQ(c.id_i, 12);
  EXPECT_EQ(c.force[0], 15);
  EXPECT_EQ(c.overlap, 31);
  const auto snaps = packing();
  const Contacts& k = *snaps[0].contacts;
  EXPECT_EQ(k.size(), frames[0].rows);  // once per pair, none with zero force
  for (std::size_t n = 0; n < k.size(); ++n) {
    EXPECT_LT((k.force_normal[n] + k.force_tangential[n] - k.force[n]).norm(), 1e-3 * k.force[n].norm() + 1e-3);
    EXPECT_GT(k.overlap[n], 0.0);
  }
  // the same columns named by keywords in another order
  const io::ContactColumns d = io::resolve_contact_columns(
      "liggghts:delta,contactArea,history,torque,force_tangential,force_normal,force,id,vel,pos", frames[0]);
  EXPECT_EQ(d.id_i, c.id_i);
  EXPECT_EQ(d.normal, c.normal);
  EXPECT_THROW(io::resolve_contact_columns("liggghts:id,force", frames[0]), io::ParseError);
}

TEST(LiggghtsReader, DumpModifyLabelAndContactPoint) {
  // `dump_modify dl label CONTACTS` writes ITEM: NUMBER OF CONTACTS / ITEM: CONTACTS ...; the
  // compute has every keyword but heatFlux, given in reverse order (label.in): 35 columns.
  io::ReadOptions o;
  o.contacts = data("liggghts/label_contacts.dump");
  o.contact_columns = "liggghts:contactPoint,delta,contactArea,history,torque,force_tangential,force_normal,force,id,vel,pos";
  const auto snaps = io::read_trajectory(data("liggghts/label_atoms.dump"), o);
  const auto frames = io::read_lammps_frames(data("liggghts/label_contacts.dump"));
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].label, "CONTACTS");
  ASSERT_EQ(snaps.size(), 1u);
  const Contacts& c = *snaps[0].contacts;
  EXPECT_EQ(c.size(), frames[0].rows);
  ASSERT_EQ(c.contact_point.size(), c.size());
  std::unordered_map<std::int64_t, std::size_t> idx;
  for (std::size_t k = 0; k < snaps[0].particles.size(); ++k) idx[snaps[0].particles.id[k]] = k;
  for (std::size_t k = 0; k < c.size(); ++k) {  // the contact point lies inside particle i
    const std::size_t i = idx[c.id_i[k]];
    const Vec3 d = snaps[0].box.minimum_image(c.contact_point[k] - snaps[0].particles.position[i]);
    EXPECT_LT(d.norm(), snaps[0].particles.radius[i] * 1.0001);
  }
  const auto ref = test::read_table(data("liggghts/label_stress.txt"));
  ASSERT_EQ(ref.size(), 1u);
  const BoxAverage b = box_average(snaps[0], {.subtract_mean_velocity = false});
  const auto ours = test::lammps_order(b.stress);
  const double V = snaps[0].box.volume();
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(ours[k], -ref[0][1 + k] / V, 1e-4 * std::abs(ref[0][1]) / V) << k;
}

}  // namespace
}  // namespace mm::coarse
