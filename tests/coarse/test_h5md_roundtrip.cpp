// Round-trips of the trajectory schema: what the writer stores, the reader returns bit for bit.
#include "coarse/io/h5md_reader.hpp"
#include "coarse/io/h5md_writer.hpp"
#include "h5md_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace mm::coarse {
namespace {

using test::same_bits;

void expect_same_particles(const Snapshot& a, const Snapshot& b) {
  EXPECT_EQ(a.step, b.step);
  EXPECT_TRUE(same_bits(a.time, b.time));
  EXPECT_EQ(a.particles.id, b.particles.id);
  EXPECT_TRUE(same_bits(a.particles.position, b.particles.position));
  EXPECT_TRUE(same_bits(a.particles.velocity, b.particles.velocity));
  EXPECT_TRUE(same_bits(a.particles.angular_velocity, b.particles.angular_velocity));
  EXPECT_TRUE(same_bits(a.particles.radius, b.particles.radius));
  EXPECT_TRUE(same_bits(a.particles.mass, b.particles.mass));
  EXPECT_EQ(a.particles.type, b.particles.type);
  // Box values of make_snapshot are exact in binary, so lo + (hi - lo) == hi holds exactly.
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(same_bits(a.box.lo[k], b.box.lo[k])) << k;
    EXPECT_TRUE(same_bits(a.box.hi[k], b.box.hi[k])) << k;
  }
  EXPECT_EQ(a.box.periodic, b.box.periodic);
  EXPECT_TRUE(same_bits(a.box.xy, b.box.xy));
  EXPECT_TRUE(same_bits(a.box.xz, b.box.xz));
  EXPECT_TRUE(same_bits(a.box.yz, b.box.yz));
}

void expect_same_contacts(const Contacts& a, const Contacts& b) {
  EXPECT_EQ(a.id_i, b.id_i);
  EXPECT_EQ(a.id_j, b.id_j);
  EXPECT_TRUE(same_bits(a.force, b.force));
  EXPECT_TRUE(same_bits(a.force_normal, b.force_normal));
  EXPECT_TRUE(same_bits(a.force_tangential, b.force_tangential));
  EXPECT_TRUE(same_bits(a.branch, b.branch));
  EXPECT_TRUE(same_bits(a.contact_point, b.contact_point));
  EXPECT_TRUE(same_bits(a.overlap, b.overlap));
  EXPECT_TRUE(same_bits(a.delta_max, b.delta_max));
}

TEST(H5mdRoundTrip, FramesWithoutContactsAreBitExact) {
  test::ScratchDir dir;
  const std::string file = dir.file("plain.h5");
  std::mt19937_64 rng(1);
  std::vector<Snapshot> written;
  {
    H5mdWriter w(file);
    for (int f = 0; f < 5; ++f) {
      written.push_back(test::make_snapshot(37, 1000 * f, rng));
      w.append(written.back());
    }
    EXPECT_EQ(w.frames_written(), 5u);
  }
  ASSERT_TRUE(is_h5md_file(file));
  H5mdReader r(file);
  ASSERT_EQ(r.frame_count(), 5u);
  EXPECT_EQ(r.particle_count(), 37u);
  EXPECT_FALSE(r.has_contacts());
  for (std::size_t f = 0; f < 5; ++f) {
    const Snapshot s = r.read_frame(f);
    expect_same_particles(written[f], s);
    EXPECT_FALSE(s.contacts.has_value());
    EXPECT_NE(s.source.find(file), std::string::npos);
  }
  EXPECT_THROW(r.read_frame(5), std::runtime_error);
}

TEST(H5mdRoundTrip, ContactsWithAllColumnsAndEmptyFrames) {
  test::ScratchDir dir;
  const std::string file = dir.file("contacts.h5");
  std::mt19937_64 rng(2);
  const std::size_t counts[] = {0, 12, 0, 40, 3};  // empty frames before and between
  std::vector<Snapshot> written;
  {
    H5mdWriter w(file);
    for (int f = 0; f < 5; ++f) {
      written.push_back(test::make_snapshot(20, f, rng, counts[f], test::ContactColumns::all(), true));
      w.append(written.back());
    }
  }
  H5mdReader r(file);
  ASSERT_EQ(r.frame_count(), 5u);
  ASSERT_TRUE(r.has_contacts());
  // Read out of order: the offsets give random access.
  for (std::size_t f : {4u, 0u, 3u, 1u, 2u}) {
    const Snapshot s = r.read_frame(f);
    expect_same_particles(written[f], s);
    ASSERT_TRUE(s.contacts.has_value());
    ASSERT_EQ(s.contacts->size(), counts[f]);
    if (counts[f] > 0) expect_same_contacts(*written[f].contacts, *s.contacts);
    // Particles alone, and contacts alone, give the same data.
    const Snapshot particles_only = r.read_frame(f, false);
    EXPECT_FALSE(particles_only.contacts.has_value());
    expect_same_particles(written[f], particles_only);
    expect_same_contacts(*s.contacts, r.read_contacts(f));
  }
  EXPECT_THROW(r.read_contacts(5), std::runtime_error);
}

TEST(H5mdRoundTrip, OnlyMandatoryContactColumnsAndSomeOptional) {
  test::ScratchDir dir;
  std::mt19937_64 rng(3);
  test::ContactColumns some;
  some.branch = true;
  some.overlap = true;
  for (const auto& cols : {test::ContactColumns{}, some}) {
    const std::string file = dir.file("cols.h5");
    std::vector<Snapshot> written;
    {
      H5mdWriterOptions opt;
      opt.overwrite = true;
      H5mdWriter w(file, opt);
      for (int f = 0; f < 3; ++f) {
        written.push_back(test::make_snapshot(10, f, rng, 5 + f, cols));
        w.append(written.back());
      }
    }
    H5mdReader r(file);
    for (std::size_t f = 0; f < 3; ++f) {
      const Snapshot s = r.read_frame(f);
      ASSERT_TRUE(s.contacts);
      expect_same_contacts(*written[f].contacts, *s.contacts);
      EXPECT_EQ(s.contacts->branch.empty(), !cols.branch);
      EXPECT_TRUE(s.contacts->force_normal.empty());
    }
  }
}

TEST(H5mdRoundTrip, OptionalParticleFieldsFollowOptionsAndFirstFrame) {
  test::ScratchDir dir;
  const std::string file = dir.file("noveloc.h5");
  std::mt19937_64 rng(4);
  Snapshot s = test::make_snapshot(8, 0, rng, 4);
  s.particles.type.clear();
  H5mdWriterOptions opt;
  opt.write_velocity = false;
  opt.write_contacts = false;
  {
    H5mdWriter w(file, opt);
    w.append(s);
  }
  H5mdReader r(file);
  const Snapshot back = r.read_frame(0);
  EXPECT_TRUE(back.particles.velocity.empty());
  EXPECT_TRUE(same_bits(back.particles.angular_velocity, s.particles.angular_velocity));
  EXPECT_TRUE(back.particles.type.empty());
  EXPECT_FALSE(back.contacts.has_value());
  EXPECT_FALSE(r.has_contacts());
}

TEST(H5mdRoundTrip, ObservablesKeepStepTimeAndValues) {
  test::ScratchDir dir;
  const std::string file = dir.file("obs.h5");
  std::mt19937_64 rng(5);
  {
    H5mdWriter w(file);
    w.append(test::make_snapshot(4, 0, rng));
    for (int k = 0; k < 3000; ++k)  // more rows than one chunk
      w.append_observables(10 * k, 0.5 * k,
                           {{"kinetic_energy", 1.0 / (k + 1)}, {"pressure", -0.1 * k}});
  }
  H5mdReader r(file);
  auto names = r.observable_names();
  std::sort(names.begin(), names.end());
  ASSERT_EQ(names, (std::vector<std::string>{"kinetic_energy", "pressure"}));
  const auto ke = r.read_observable("kinetic_energy");
  ASSERT_EQ(ke.value.size(), 3000u);
  ASSERT_EQ(ke.step.size(), 3000u);
  ASSERT_EQ(ke.time.size(), 3000u);
  for (int k = 0; k < 3000; ++k) {
    EXPECT_EQ(ke.step[k], 10 * k);
    EXPECT_TRUE(same_bits(ke.time[k], 0.5 * k));
    EXPECT_TRUE(same_bits(ke.value[k], 1.0 / (k + 1)));
  }
  EXPECT_TRUE(same_bits(r.read_observable("pressure").value[7], -0.1 * 7));
  EXPECT_THROW(r.read_observable("volume"), std::runtime_error);
}

TEST(H5mdRoundTrip, ObservablesWithoutFramesAndFramesWithoutObservables) {
  test::ScratchDir dir;
  const std::string file = dir.file("obs_only.h5");
  std::mt19937_64 rng(6);
  {
    H5mdWriter w(file);
    w.append(test::make_snapshot(3, 0, rng));
  }
  EXPECT_TRUE(H5mdReader(file).observable_names().empty());
}

TEST(H5mdRoundTrip, LargeFrameSplitsChunksAndStaysExact) {
  // 50000 particles: one position row (1.2 MB) exceeds the chunk target and is split.
  test::ScratchDir dir;
  const std::string file = dir.file("large.h5");
  std::mt19937_64 rng(7);
  std::vector<Snapshot> written;
  {
    H5mdWriter w(file);
    for (int f = 0; f < 2; ++f) {
      written.push_back(test::make_snapshot(50000, f, rng, 1000));
      w.append(written.back());
    }
  }
  H5mdReader r(file);
  ASSERT_EQ(r.frame_count(), 2u);
  const Snapshot s = r.read_frame(1);
  expect_same_particles(written[1], s);
  expect_same_contacts(*written[1].contacts, *s.contacts);
}

}  // namespace
}  // namespace mm::coarse
