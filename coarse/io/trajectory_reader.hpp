#pragma once
// One entry point for every dump format: format detection by content, then the whole trajectory
// as Snapshots (contacts attached when a contact file is given or found). docs/dump-formats.md.
#include <memory>
#include <string>
#include <vector>

#include "coarse/io/read_options.hpp"
#include "coarse/snapshot.hpp"

namespace mm::coarse::io {

// By content: `ITEM:` first line -> lammps (LIGGGHTS writes the same text; its contact tables
// differ: choose `liggghts` for them); 8 numbers then 14-number lines -> mercurydpm; HDF5
// signature -> h5md. A pattern with `*` is judged by its first file. Throws when unknown.
DumpFormat detect_format(const std::string& path);

// Files matching a pattern with one `*` (e.g. dump.*.txt), sorted by the number `*` stands for;
// a path without `*` is returned as is.
std::vector<std::string> expand_pattern(const std::string& pattern);

// Frame by frame, each file read forwards once (memory: one frame). LAMMPS/LIGGGHTS: atom frames
// in increasing step order, the contact frame of the same step attached (contact frames of other
// steps skipped; none matching at all is an error at the end). MercuryDPM: .data snapshots with
// the .fstat snapshot of the same time. H5MD: through H5mdReader.
class SnapshotSource {
 public:
  virtual ~SnapshotSource() = default;
  virtual bool next(Snapshot& s) = 0;  // false after the last frame
};
std::unique_ptr<SnapshotSource> open_trajectory(const std::string& path, const ReadOptions& options);

// The whole trajectory in memory (open_trajectory until the end).
std::vector<Snapshot> read_trajectory(const std::string& path, const ReadOptions& options);

}  // namespace mm::coarse::io
