#pragma once
// One fuzz input through every text parser of coarse/io. The only acceptable failure is a
// ParseError (or invalid_argument for impossible option values); anything else -- a crash, a
// bad_alloc, an out_of_range -- escapes and is a bug. Used by the libFuzzer target
// (dump_fuzzer.cpp) and by the bounded run in tests/coarse/test_dump_fuzz.cpp.
#include <cstdint>
#include <fstream>
#include <string>

#include "coarse/io/lammps_atoms.hpp"
#include "coarse/io/lammps_dump.hpp"
#include "coarse/io/lammps_local.hpp"
#include "coarse/io/mercury.hpp"
#include "coarse/io/trajectory_reader.hpp"

namespace mm::coarse::fuzz {

// `dir` must exist; the input is written to dir/input.data (a .data companion dir/base.data is
// made once so that the input is also read as an .fstat).
inline void run_dump_parsers(const std::uint8_t* bytes, std::size_t size, const std::string& dir) {
  const std::string input = dir + "/input.data", base = dir + "/base.data";
  std::ofstream(input, std::ios::binary).write(reinterpret_cast<const char*>(bytes), static_cast<std::streamsize>(size));
  {
    std::ifstream probe(base);
    if (!probe) std::ofstream(base) << "3 0 0 0 0 10 10 10\n"
                                       "1 1 1 0 0 0 0.5 0 0 0 0 0 0 0\n2 1 1 0 0 0 0.5 0 0 0 0 0 0 0\n"
                                       "3 1 1 0 0 0 0.5 0 0 0 0 0 0 0\n";
  }
  io::ReadOptions o;
  o.density = 1.0;
  o.radius = 0.5;
  try {
    for (const io::LammpsFrame& f : io::read_lammps_frames(input)) {
      if (f.label == "ATOMS") {
        const Snapshot s = io::snapshot_from_atoms(f, o);
        (void)s;
      } else {
        Snapshot s;
        s.step = f.step;
        for (std::int64_t id = 1; id <= 64; ++id) {
          s.particles.id.push_back(id);
          s.particles.position.emplace_back(0.1 * id, 0, 0);
        }
        for (const char* spec : {"i=1 j=2 f=3,4,5", "lammps-granular", "liggghts"}) {
          try {
            io::contacts_from_local(f, io::resolve_contact_columns(spec, f), s, o);
          } catch (const io::ParseError&) {
          }
        }
      }
    }
  } catch (const io::ParseError&) {
  }
  try {
    io::detect_format(input);
  } catch (const io::ParseError&) {
  }
  try {  // the streaming matcher, with the input as its own contact file
    io::ReadOptions t = o;
    t.format = io::DumpFormat::lammps;
    t.contacts = input;
    t.contact_columns = "i=1 j=2 f=3,4,5";
    io::read_trajectory(input, t);
  } catch (const io::ParseError&) {
  }
  try {
    io::read_mercury(input, o);
  } catch (const io::ParseError&) {
  }
  try {
    io::ReadOptions m = o;
    m.contacts = input;  // the input as the .fstat of a valid .data
    io::read_mercury(base, m);
  } catch (const io::ParseError&) {
  }
  try {
    io::read_mercury_restart(input);
  } catch (const io::ParseError&) {
  }
}

}  // namespace mm::coarse::fuzz
