// Hostile and broken input: every reader answers with a ParseError naming the file, the line and
// what was expected; never a crash, never an allocation the file size cannot justify.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <zlib.h>

#include <cmath>

#include "coarse/io/lammps_dump.hpp"
#include "coarse/io/mercury.hpp"
#include "coarse/io/trajectory_reader.hpp"
#include "dump_fixtures.hpp"

namespace mm::coarse {
namespace {

using test::data;

const char* kHeader =
    "ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\n"
    "ITEM: ATOMS id type x y z radius mass\n";

// The error message of reading `text` as a LAMMPS atom dump (with `contacts` when given).
std::string error_of(const std::string& text, const std::string& contacts_text = "", io::ReadOptions o = {}) {
  test::TempDir tmp("bad");
  const std::string path = tmp.write("atoms.dump", text);
  if (!contacts_text.empty()) o.contacts = tmp.write("contacts.dump", contacts_text);
  try {
    io::read_trajectory(path, o);
  } catch (const io::ParseError& e) {
    return e.what();
  }
  return "no error";
}

void expect_error(const std::string& message, const std::string& where, const std::string& what) {
  EXPECT_NE(message.find(where), std::string::npos) << message;
  EXPECT_NE(message.find(what), std::string::npos) << message;
}

TEST(DumpBadInput, LammpsAtomDumps) {
  const std::string ok = std::string(kHeader) + "1 1 1 1 1 0.5 1\n2 1 2 2 2 0.5 1\n";
  EXPECT_EQ(error_of(ok), "no error");
  expect_error(error_of(std::string(kHeader) + "1 1 1 1 1 0.5 1\n"), "atoms.dump:11:", "expected row 2 of 2");
  expect_error(error_of(std::string(kHeader) + "1 1 1 1 1 0.5 1\n2 1 nan 2 2 0.5 1\n"), "atoms.dump:11:", "`nan` is not a finite number (x)");
  expect_error(error_of(std::string(kHeader) + "1 1 1 1 1 0.5 1\n2 1 2 two 2 0.5 1\n"), "atoms.dump:11:", "`two`");
  expect_error(error_of(std::string(kHeader) + "1 1 1 1 1 0.5 1\n2 1 2 2 0.5 1\n"), "atoms.dump:11:", "6 values, expected 7");
  expect_error(error_of(std::string(kHeader) + "1 1 1 1 1 0.5 1\n1 1 2 2 2 0.5 1\n"), "atoms.dump:11", "id 1 appears twice");
  expect_error(error_of(std::string(kHeader) + "1 1 1 1 1 -0.5 1\n2 1 2 2 2 0.5 1\n"), "atoms.dump:10", "radius -0.5");
  // absurd count in a tiny file: refused before any allocation
  std::string huge = kHeader;
  huge.replace(huge.find("\n2\n"), 3, "\n900000000000000\n");
  expect_error(error_of(huge), "atoms.dump:9:", "can hold at most");
  std::string negative = kHeader;
  negative.replace(negative.find("\n2\n"), 3, "\n-5\n");
  expect_error(error_of(negative), "atoms.dump:4:", "negative count");
  // missing columns
  std::string no_radius = kHeader;
  no_radius.replace(no_radius.find(" radius mass"), 12, " mass");
  expect_error(error_of(no_radius + "1 1 1 1 1 1\n2 1 2 2 2 1\n"), "atoms.dump:9:", "--radius");
  std::string no_mass = kHeader;
  no_mass.replace(no_mass.find(" mass"), 5, "");
  expect_error(error_of(no_mass + "1 1 1 1 1 0.5\n2 1 2 2 2 0.5\n"), "atoms.dump:9:", "--density");
  // given but unusable: said so, not "give --density" (which was given)
  for (const double bad : {-5.0, std::nan("")}) {
    io::ReadOptions o;
    o.density = bad;
    expect_error(error_of(no_mass + "1 1 1 1 1 0.5\n2 1 2 2 2 0.5\n", "", o), "atoms.dump:9:",
                 "--density " + fmt::format("{}", bad) + " is not a positive number");
    o = {};
    o.radius = bad;
    expect_error(error_of(no_radius + "1 1 1 1 1 1\n2 1 2 2 2 1\n", "", o), "atoms.dump:9:",
                 "--radius " + fmt::format("{}", bad) + " is not a positive number");
  }
  std::string no_z = kHeader;
  no_z.replace(no_z.find(" z "), 3, " q ");
  expect_error(error_of(no_z + "1 1 1 1 1 0.5 1\n2 1 2 2 2 0.5 1\n"), "atoms.dump:9:", "only 2 of the three");
  // broken structure
  expect_error(error_of("ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n"), "atoms.dump:4:", "file ends");
  expect_error(error_of("ITEM: TIMESTEP\n100\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n"), "atoms.dump:6:", "box bounds");
  expect_error(error_of("ITEM: TIMESTEP\n100\nITEM: BOX BOUNDS pq pp pp\n"), "atoms.dump:3:", "boundary flag `pq`");
  expect_error(error_of("ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp pp\n0 10\n5 1\n0 10\n"), "atoms.dump:8:", "not above");
  expect_error(error_of("ITEM: TIMESTEP\n100\nITEM: WHATEVER\n"), "atoms.dump:3:", "unknown item");
  expect_error(error_of(std::string("junk\n")), "atoms.dump:1:", "unknown dump format");
  expect_error(error_of(std::string("\nITEM: TIMESTEP\n")), "atoms.dump:1:", "blank first line");
  expect_error(error_of(std::string("\r")), "atoms.dump:1:", "blank first line");  // a libFuzzer find
  expect_error(error_of(std::string("ITEM: TIMESTEP\n1\0 2\n", 19)), "atoms.dump:2:", "NUL byte");
  expect_error(error_of(std::string(kHeader) + "1 1 1 1 1 0.5 1\nITEM: TIMESTEP\n"), "atoms.dump:11:", "after 1 of the 2");
  expect_error(error_of(std::string(3u << 20, 'x')), "atoms.dump:1:", "longer than 1 MiB");
  // frames are streamed: steps must increase
  std::string earlier = ok;
  earlier.replace(earlier.find("\n100\n"), 5, "\n50\n");
  expect_error(error_of(ok + earlier), "atoms.dump:12:", "step 50 after step 100");
}

TEST(DumpBadInput, LammpsContactDumps) {
  const std::string atoms = std::string(kHeader) + "1 1 1 1 1 0.5 1\n2 1 2 1 1 0.6 1\n";
  const std::string head =
      "ITEM: TIMESTEP\n100\nITEM: NUMBER OF ENTRIES\n1\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\n"
      "ITEM: ENTRIES c_pl[1] c_pl[2] c_pp[2] c_pp[3] c_pp[4] c_pp[5] c_pp[6] c_pp[7]\n";
  EXPECT_EQ(error_of(atoms, head + "1 2 -1 0 0 0 0 0\n"), "no error");
  expect_error(error_of(atoms, head + "1 3 -1 0 0 0 0 0\n"), "contacts.dump:10:", "atom id 3 is not in the atom dump");
  expect_error(error_of(atoms, head + "1 2.5 -1 0 0 0 0 0\n"), "contacts.dump:10:", "not an integer");
  expect_error(error_of(atoms, head + "1 1 -1 0 0 0 0 0\n"), "contacts.dump:10:", "with itself");
  std::string other_step = head;
  other_step.replace(other_step.find("100"), 3, "200");
  expect_error(error_of(atoms, other_step + "1 2 -1 0 0 0 0 0\n"), "contacts.dump", "no contact frame has the step");
  io::ReadOptions cols;
  cols.contact_columns = "i=c_pl[1] j=c_pl[2] f=c_pp[9],c_pp[3],c_pp[4]";
  expect_error(error_of(atoms, head + "1 2 -1 0 0 0 0 0\n", cols), "contacts.dump:9:", "`c_pp[9]`");
  cols.contact_columns = "i=1 j=2 f=3,4,99";
  expect_error(error_of(atoms, head + "1 2 -1 0 0 0 0 0\n", cols), "contacts.dump:9:", "columns 1..8");
  cols.contact_columns = "i=1 f=3,4,5";
  expect_error(error_of(atoms, head + "1 2 -1 0 0 0 0 0\n", cols), "contacts.dump:9:", "need i= and j=");
  cols.contact_columns = "liggghts";
  expect_error(error_of(atoms, head + "1 2 -1 0 0 0 0 0\n", cols), "contacts.dump:9:", "make 32 columns, the table has 8");
  // a contact dump that ends before the atom dump: truncated, not a frame without contacts
  std::string second_atoms = atoms, second_contacts = head + "1 2 -1 0 0 0 0 0\n";
  second_atoms.replace(second_atoms.find("100"), 3, "200");
  second_contacts.replace(second_contacts.find("100"), 3, "200");
  EXPECT_EQ(error_of(atoms + second_atoms, head + "1 2 -1 0 0 0 0 0\n" + second_contacts), "no error");
  expect_error(error_of(atoms + second_atoms, head + "1 2 -1 0 0 0 0 0\n"), "contacts.dump: ends at step 100",
               "before the atom frame of step 200");
  // a contact dump given as the atom dump
  expect_error(error_of(head + "1 2 -1 0 0 0 0 0\n"), "atoms.dump:1:", "give it as the contact file");
}

TEST(DumpBadInput, TruncatedGzip) {
  const std::string gz = test::slurp(data("lammps/atoms.dump.gz"));
  test::TempDir tmp("gz");
  const std::string cut = tmp.write("cut.dump.gz", gz.substr(0, gz.size() / 2));
  try {
    io::read_trajectory(cut, {});
    FAIL() << "a truncated gzip file must be refused";
  } catch (const io::ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.dump.gz:"), std::string::npos) << e.what();
  }
}

TEST(DumpBadInput, MercuryFiles) {
  test::TempDir tmp("mercury");
  auto err = [&](const std::string& data_text, const std::string& fstat_text = "") {
    const std::string d = tmp.write("x.data", data_text);
    std::filesystem::remove(tmp.dir / "x.fstat");
    if (!fstat_text.empty()) tmp.write("x.fstat", fstat_text);
    try {
      io::ReadOptions o;
      o.density = 2000;
      io::read_mercury(d, o);
    } catch (const io::ParseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string one = "1 0 0 0 0 10 10 10\n1 1 1 0 0 0 0.5 0 0 0 0 0 0 0\n";
  EXPECT_EQ(err(one), "no error");
  expect_error(err("1 0 0 0 0 10 10 10\n1 1 1 0 0 0 0.5 0 0 0 0 0 0\n"), "x.data:2:", "a particle line has 14");
  expect_error(err("5 0 0 0 0 10 10 10\n1 1 1 0 0 0 0.5 0 0 0 0 0 0 0\n"), "x.data:1:", "can hold at most");
  expect_error(err("2 0 0 0 0 10 10 10\n1 1 1 0 0 0 0.5 0 0 0 0 0 0 0\n" + std::string(100, ' ') + "\n"), "x.data:3:", "a particle line has 14");
  expect_error(err("2 0 0 0 0 10 10 10\n1 1 1 0 0 0 0.5 0 0 0 0 0 0 0\n" + std::string(100, ' ')), "x.data:3:", "a particle line has 14");
  expect_error(err("99999999999 0 0 0 0 10 10 10\n"), "x.data:1:", "can hold at most");
  expect_error(err("1 0 0 0 10 10\n"), "x.data:1:", "only 3D");
  expect_error(err("1 0 0 0 0 10 10 10\n1 1 1 0 0 0 -0.5 0 0 0 0 0 0 0\n"), "x.data:2:", "radius -0.5");
  expect_error(err("1 0 0 0 0 10 10 10\n1 1 inf 0 0 0 0.5 0 0 0 0 0 0 0\n"), "x.data:2:", "`inf`");
  const std::string fhead = "# 0 1\n# 0 0 0 10 10 10\n# 0.5 0.5 0 0 0 0\n";
  expect_error(err(one, fhead + "0 0 7 1 1 1 0.1 0 1 0 1 0 0 0 1 0\n"), "x.fstat:4:", "particle 0 or 7");
  expect_error(err(one, fhead + "0 0 7 1 1 1 0.1 0 1 0 1 0 0 0 1\n"), "x.fstat:4:", "16 (time i j");
  expect_error(err(one, "0 0 7\n"), "x.fstat:1:", "`# time ...`");
  io::MercuryReport rep;
  const std::string d = tmp.write("w.data", one);
  tmp.write("w.fstat", fhead + "0 0 -1 1 1 1 0.1 0 1 0 1 0 0 0 1 0\n");
  io::ReadOptions o;
  o.density = 1;
  const auto s = io::read_mercury(d, o, &rep);
  EXPECT_EQ(rep.wall_contacts, 1u);  // walls (negative j) are counted, not kept
  EXPECT_EQ(s[0].contacts->size(), 0u);
}

}  // namespace
}  // namespace mm::coarse
