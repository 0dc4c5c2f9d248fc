#pragma once
// What a reader needs beyond the file itself: overrides for what the file does not say.
#include <string>

namespace mm::coarse::io {

enum class DumpFormat { automatic, lammps, liggghts, mercurydpm, h5md };

struct ReadOptions {
  DumpFormat format = DumpFormat::automatic;
  // Contact file for LAMMPS/LIGGGHTS atom dumps (dump local). MercuryDPM: the .fstat beside the
  // .data is found by itself; this overrides it.
  std::string contacts;
  // Column mapping of the contact file: a preset name or an explicit list (lammps_local.hpp).
  // Empty: "lammps-granular" for LAMMPS, the default pair/gran/local keywords for LIGGGHTS.
  std::string contact_columns;
  // Material density: mass = density * 4/3 pi r^3 when the dump has no mass column.
  double density = 0.0;
  // Radius of every particle when the dump has no radius/diameter column.
  double radius = 0.0;
  // Keep contact-file entries whose force is exactly zero (LAMMPS pair/local lists every pair
  // within the neighbour cutoff, touching or not). Default: drop them.
  bool keep_zero_force_contacts = false;
};

DumpFormat parse_dump_format(const std::string& name);  // auto|lammps|liggghts|mercurydpm|h5md
const char* to_string(DumpFormat f);

}  // namespace mm::coarse::io
