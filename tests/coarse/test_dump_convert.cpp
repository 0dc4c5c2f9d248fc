// `micromacro convert`: real LAMMPS and MercuryDPM dumps -> H5MD -> back, the same snapshots and
// the same box-averaged stress.
#include <gtest/gtest.h>

#include <cstdlib>

#include "coarse/fields/box_average.hpp"
#include "coarse/io/convert.hpp"
#include "coarse/io/h5md_reader.hpp"
#include "coarse/io/trajectory_reader.hpp"
#include "dump_fixtures.hpp"

namespace mm::coarse {
namespace {

using test::data;

void expect_same(const std::vector<Snapshot>& a, const std::vector<Snapshot>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].step, b[k].step);
    EXPECT_EQ(a[k].particles.id, b[k].particles.id);
    EXPECT_EQ(a[k].particles.position, b[k].particles.position);
    EXPECT_EQ(a[k].particles.radius, b[k].particles.radius);
    ASSERT_TRUE(b[k].contacts);
    EXPECT_EQ(a[k].contacts->size(), b[k].contacts->size());
    const BoxAverage x = box_average(a[k]), y = box_average(b[k]);
    EXPECT_LE((x.stress - y.stress).norm(), 1e-12 * x.stress.norm());
  }
}

TEST(DumpConvert, LammpsAtomsAndContactsRoundTripThroughH5md) {
  test::TempDir tmp("convert_lammps");
  io::ReadOptions o;
  o.contacts = data("lammps/contacts.dump");
  const std::string out = (tmp.dir / "t.h5").string();
  const io::ConvertReport r = io::convert_to_h5md(data("lammps/atoms.dump"), out, o, false);
  EXPECT_EQ(r.format, io::DumpFormat::lammps);
  EXPECT_EQ(r.frames, 2u);
  EXPECT_EQ(r.particles, 200u);
  EXPECT_EQ(io::detect_format(out), io::DumpFormat::h5md);
  expect_same(io::read_trajectory(data("lammps/atoms.dump"), o), io::read_trajectory(out, {}));
  EXPECT_ANY_THROW(io::convert_to_h5md(data("lammps/atoms.dump"), out, o, false));  // no silent overwrite
}

TEST(DumpConvert, MercuryThroughTheProgram) {
  test::TempDir tmp("convert_mercury");
  const std::string out = (tmp.dir / "m.h5").string();
  const std::string cmd = std::string(MM_BINARY) + " convert " + data("mercurydpm/smoke.data.gz") + " --out " + out + " > " +
                          (tmp.dir / "log.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << test::slurp((tmp.dir / "log.txt").string());
  EXPECT_NE(test::slurp((tmp.dir / "log.txt").string()).find("4 frames of 500 particles"), std::string::npos);
  expect_same(io::read_trajectory(data("mercurydpm/smoke.data.gz"), {}), io::read_trajectory(out, {}));
  // a bad input gives the file and line on stderr and a non-zero status
  const std::string bad = tmp.write("bad.dump", "ITEM: TIMESTEP\nabc\n");
  const std::string cmd2 = std::string(MM_BINARY) + " convert " + bad + " --out " + (tmp.dir / "x.h5").string() + " > " +
                           (tmp.dir / "log2.txt").string() + " 2>&1";
  EXPECT_NE(std::system(cmd2.c_str()), 0);
  EXPECT_NE(test::slurp((tmp.dir / "log2.txt").string()).find("bad.dump:2:"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(tmp.dir / "x.h5"));
  EXPECT_FALSE(std::filesystem::exists(tmp.dir / "x.h5.part"));
}

}  // namespace
}  // namespace mm::coarse
