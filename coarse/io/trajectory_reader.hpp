#pragma once
// One entry point for every dump format: format detection by content, then the whole trajectory
// as Snapshots (contacts attached when a contact file is given or found). docs/dump-formats.md.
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

// The whole trajectory, in file order (time order for per-step files). H5MD is read by the
// H5MD reader, not here.
std::vector<Snapshot> read_trajectory(const std::string& path, const ReadOptions& options);

}  // namespace mm::coarse::io
