// LAMMPS dump custom / dump local reading details, on files written by Debian's lmp.
#include <gtest/gtest.h>

#include "coarse/fields/box_average.hpp"
#include "coarse/io/lammps_dump.hpp"
#include "coarse/io/trajectory_reader.hpp"
#include "dump_fixtures.hpp"

namespace mm::coarse {
namespace {

using test::data;

TEST(LammpsReader, UnsortedIdsAreSortedAndEveryColumnLands) {
  const auto frames = io::read_lammps_frames(data("lammps/atoms.dump"));
  ASSERT_EQ(frames.size(), 2u);
  const auto& f = frames[0];
  EXPECT_EQ(f.label, "ATOMS");
  EXPECT_EQ(f.rows, 200u);
  EXPECT_NE(f.at(0, f.column("id")), 1.0);  // the file is not sorted (atom_modify sort)
  const auto snaps = io::read_trajectory(data("lammps/atoms.dump"), {});
  const Particles& p = snaps[0].particles;
  ASSERT_EQ(p.size(), 200u);
  for (std::size_t k = 0; k < p.size(); ++k) EXPECT_EQ(p.id[k], static_cast<std::int64_t>(k + 1));
  // the first row of the file (id 131) is found at index 130 with all its values
  const std::size_t k = 130;
  EXPECT_EQ(p.id[k], static_cast<std::int64_t>(f.at(0, f.column("id"))));
  EXPECT_EQ(p.radius[k], f.at(0, f.column("radius")));
  EXPECT_EQ(p.mass[k], f.at(0, f.column("mass")));
  EXPECT_EQ(p.position[k].z(), f.at(0, f.column("z")));
  EXPECT_EQ(p.velocity[k].y(), f.at(0, f.column("vy")));
  EXPECT_EQ(p.angular_velocity[k].x(), f.at(0, f.column("omegax")));
  EXPECT_EQ(p.type[k], 1);
  EXPECT_TRUE(snaps[0].box.periodic[0] && snaps[0].box.periodic[1] && snaps[0].box.periodic[2]);
  EXPECT_FALSE(snaps[0].contacts.has_value());
}

TEST(LammpsReader, GzipCopyEqualsText) {
  const auto a = io::read_trajectory(data("lammps/atoms.dump"), {});
  const auto b = io::read_trajectory(data("lammps/atoms.dump.gz"), {});
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t s = 0; s < a.size(); ++s) {
    EXPECT_EQ(a[s].step, b[s].step);
    EXPECT_EQ(a[s].particles.position, b[s].particles.position);
    EXPECT_EQ(a[s].particles.velocity, b[s].particles.velocity);
  }
}

TEST(LammpsReader, PerStepFilesWithScaledPositionsDiameterUnitsAndTime) {
  EXPECT_EQ(io::detect_format(data("lammps/frames/dump.*.txt")), io::DumpFormat::lammps);
  const auto files = io::expand_pattern(data("lammps/frames/dump.*.txt"));
  ASSERT_EQ(files.size(), 2u);
  EXPECT_NE(files[0].find("dump.14500.txt"), std::string::npos);
  const auto frames = io::read_lammps_frames(files[1]);
  EXPECT_EQ(frames[0].units, "lj");
  ASSERT_TRUE(frames[0].time.has_value());
  EXPECT_DOUBLE_EQ(*frames[0].time, 15000 * 0.0037);

  io::ReadOptions o;
  o.density = 2000.0;  // no mass column: mass from the density
  const auto scaled = io::read_trajectory(data("lammps/frames/dump.*.txt"), o);
  const auto plain = io::read_trajectory(data("lammps/atoms.dump"), {});
  ASSERT_EQ(scaled.size(), plain.size());
  for (std::size_t s = 0; s < plain.size(); ++s) {
    EXPECT_EQ(scaled[s].step, plain[s].step);
    for (std::size_t k = 0; k < plain[s].particles.size(); ++k) {
      EXPECT_LT((scaled[s].particles.position[k] - plain[s].particles.position[k]).norm(), 1e-12);
      EXPECT_DOUBLE_EQ(scaled[s].particles.radius[k], plain[s].particles.radius[k]);
      EXPECT_NEAR(scaled[s].particles.mass[k], plain[s].particles.mass[k], 1e-9 * plain[s].particles.mass[k]);
    }
  }
  EXPECT_DOUBLE_EQ(scaled[1].time, 55.5);
}

TEST(LammpsReader, UnwrappedPositionsGiveTheSameStress) {
  // xu yu zu leave the box (47 of 200 atoms here); the minimum-image branch makes that irrelevant.
  io::ReadOptions o;
  o.contacts = data("lammps/contacts.dump");
  const auto unwrapped = io::read_trajectory(data("lammps/unwrapped.dump"), o);
  const auto wrapped = io::read_trajectory(data("lammps/atoms.dump"), o);
  ASSERT_EQ(unwrapped.size(), wrapped.size());
  std::size_t outside = 0;
  for (std::size_t s = 0; s < wrapped.size(); ++s) {
    for (const Vec3& x : unwrapped[s].particles.position)
      outside += (x.array() < unwrapped[s].box.lo.array()).any() || (x.array() > unwrapped[s].box.hi.array()).any();
    const BoxAverage a = box_average(wrapped[s]), b = box_average(unwrapped[s]);
    EXPECT_LT((a.contact_stress - b.contact_stress).norm(), 1e-10 * a.contact_stress.norm());
  }
  EXPECT_GT(outside, 0u);
}

TEST(LammpsReader, ContactFilesGivenAsAPattern) {
  // the real contact dump split into one file per step, read back through `contacts.*.dump`
  test::TempDir tmp("split");
  const std::string text = test::slurp(data("lammps/contacts.dump"));
  const std::size_t second = text.find("ITEM: TIMESTEP", 1);
  tmp.write("contacts.14500.dump", text.substr(0, second));
  tmp.write("contacts.15000.dump", text.substr(second));
  io::ReadOptions one, split;
  one.contacts = data("lammps/contacts.dump");
  split.contacts = (tmp.dir / "contacts.*.dump").string();
  const auto a = io::read_trajectory(data("lammps/atoms.dump"), one);
  const auto b = io::read_trajectory(data("lammps/atoms.dump"), split);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t s = 0; s < a.size(); ++s) {
    ASSERT_TRUE(b[s].contacts);
    EXPECT_EQ(a[s].contacts->id_i, b[s].contacts->id_i);
    EXPECT_EQ(a[s].contacts->force, b[s].contacts->force);
  }
}

TEST(LammpsReader, TriclinicBoxIsReadAndTheBoxAverageRefusesIt) {
  io::ReadOptions o;
  o.contacts = data("lammps/triclinic_contacts.dump");
  o.contact_columns = "i=1 j=2 fn=3,4,5 ft=6,7,8";  // numbered columns (c_pp[2..7])
  const auto snaps = io::read_trajectory(data("lammps/triclinic.dump"), [&] {
    io::ReadOptions r = o;
    r.density = 2000;
    return r;
  }());
  ASSERT_EQ(snaps.size(), 1u);
  const Box& b = snaps[0].box;
  EXPECT_TRUE(b.triclinic());
  EXPECT_DOUBLE_EQ(b.xy, 1.5);
  EXPECT_DOUBLE_EQ(b.xz, -0.8);
  EXPECT_DOUBLE_EQ(b.yz, 0.6);
  // the dump gives the bounding box; the cell is the one of the orthogonal run before the tilt
  const auto ortho = io::read_trajectory(data("lammps/atoms.dump"), {});
  EXPECT_NEAR(b.lo.x(), ortho[1].box.lo.x(), 1e-12);
  EXPECT_NEAR(b.hi.x(), ortho[1].box.hi.x(), 1e-12);
  EXPECT_NEAR(b.hi.y(), ortho[1].box.hi.y(), 1e-12);
  EXPECT_NEAR(b.hi.z(), ortho[1].box.hi.z(), 1e-12);
  ASSERT_TRUE(snaps[0].contacts.has_value());
  EXPECT_GT(snaps[0].contacts->size(), 500u);
  try {
    box_average(snaps[0]);
    FAIL() << "a triclinic box must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("triclinic"), std::string::npos) << e.what();
  }
}

TEST(LammpsReader, ContactsListedTwiceAreKeptOnce) {
  // Rewrite the real contact dump with every pair also listed reversed, (j,i) with -f, as a dump
  // with newton on and a full list would: the stress must not change.
  const std::string text = test::slurp(data("lammps/contacts.dump"));
  std::istringstream in(text);
  std::ostringstream out;
  std::string line;
  std::vector<std::string> rows;
  auto flush = [&] {
    for (const std::string& r : rows) out << r << "\n";
    for (const std::string& r : rows) {  // the reversed copies
      std::istringstream s(r);
      std::vector<std::string> t;
      std::string w;
      while (s >> w) t.push_back(w);
      std::swap(t[1], t[2]);
      for (std::size_t c = 0; c < t.size(); ++c) {
        std::string v = t[c];
        if (c >= 4) v = v[0] == '-' ? v.substr(1) : "-" + v;
        out << v << (c + 1 < t.size() ? " " : "\n");
      }
    }
    rows.clear();
  };
  std::size_t count_line = 0;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.rfind("ITEM:", 0) == 0) {
      flush();
      out << line << "\n";
      if (line == "ITEM: NUMBER OF ENTRIES") count_line = lineno + 1;
      continue;
    }
    if (static_cast<std::size_t>(lineno) == count_line) { out << 2 * std::stoul(line) << "\n"; continue; }
    if (line.find(' ') == std::string::npos || lineno < 10 || std::count(line.begin(), line.end(), ' ') < 5) {
      out << line << "\n";
      continue;
    }
    rows.push_back(line);
  }
  flush();
  test::TempDir tmp("twice");
  const std::string doubled = tmp.write("contacts2.dump", out.str());
  io::ReadOptions once, twice;
  once.contacts = data("lammps/contacts.dump");
  twice.contacts = doubled;
  const auto a = io::read_trajectory(data("lammps/atoms.dump"), once);
  const auto b = io::read_trajectory(data("lammps/atoms.dump"), twice);
  for (std::size_t s = 0; s < a.size(); ++s) {
    ASSERT_EQ(a[s].contacts->size(), b[s].contacts->size());
    const BoxAverage x = box_average(a[s]), y = box_average(b[s]);
    EXPECT_LT((x.contact_stress - y.contact_stress).norm(), 1e-12 * x.contact_stress.norm());
  }
}

}  // namespace
}  // namespace mm::coarse
