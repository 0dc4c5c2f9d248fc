#pragma once
// MercuryDPM output: `.data` (particles), `.fstat` (contacts), `.restart` (box, species,
// periodicity, time step). Formats and sign conventions: docs/dump-formats.md.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "coarse/io/read_options.hpp"
#include "coarse/snapshot.hpp"

namespace mm::coarse::io {

struct MercuryRestart {
  Box box;                        // at the time of the restart (periodic flags from Boundaries)
  double time_step = 0.0;
  std::vector<double> species_density;  // by species index
  std::vector<int> particle_species;    // by particle id (the restart's particles)
  std::vector<std::string> boundaries;  // class names, e.g. PeriodicBoundary
};

MercuryRestart read_mercury_restart(const std::string& path);

struct MercuryReport {
  std::size_t snapshots = 0, contact_lines = 0, wall_contacts = 0, unpaired = 0;
  std::string restart, fstat;  // files used ("" when absent)
};

// Frame by frame: the .data snapshot and the .fstat snapshot of the same time (both files are read
// forwards once; fstat snapshots of times without a .data snapshot are skipped and counted).
class MercurySource {
 public:
  MercurySource(const std::string& data_path, const ReadOptions& options);
  ~MercurySource();
  bool next(Snapshot& s);  // false after the last snapshot
  const MercuryReport& report() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reads path.data, and beside it (same stem) path.fstat and path.restart when present (or
// options.contacts for the fstat). Particle id = its line index in the snapshot (MercuryDPM's
// order of ids). Mass = species density * 4/3 pi r^3 (options.density overrides).
std::vector<Snapshot> read_mercury(const std::string& data_path, const ReadOptions& options, MercuryReport* report = nullptr);

}  // namespace mm::coarse::io
