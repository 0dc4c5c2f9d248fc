#pragma once
// Reads micromacro's trajectory schema (docs/trajectory-format.md): H5MD 1.1 particles/all plus our
// contacts and observables extensions. Files of other H5MD writers are read as far as they follow
// the same particles/all layout (box offset and tilt default to zero when absent).
// Not thread-safe (the Debian HDF5 build is not): use one reader per thread with external locking.

#include "coarse/snapshot.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace mm::coarse {

class H5mdReader {
 public:
  // Clear error if the file is not HDF5, has no /h5md group or no /particles/all/position.
  explicit H5mdReader(const std::string& path);
  H5mdReader(H5mdReader&&) noexcept;
  H5mdReader& operator=(H5mdReader&&) noexcept;
  ~H5mdReader();

  // Frames complete in every time-dependent dataset (a writer killed mid-frame leaves a few
  // datasets one row longer; those rows are not counted).
  std::size_t frame_count() const;
  std::size_t particle_count() const;
  // step and time of every frame (cheap: no particle data read); time is NaN if the file has none.
  std::vector<std::int64_t> steps() const;
  std::vector<double> times() const;
  bool has_contacts() const;
  // contacts is filled (possibly empty) when the file has /contacts/all, nullopt otherwise.
  Snapshot read_frame(std::size_t frame) const { return read_frame(frame, true); }
  // with_contacts = false skips the contacts (most of a frame's bytes): contacts stays nullopt.
  Snapshot read_frame(std::size_t frame, bool with_contacts) const;
  // The contacts of one frame alone (empty when the file has none).
  Contacts read_contacts(std::size_t frame) const;

  std::vector<std::string> observable_names() const;
  // step, time and values of one observable series
  struct Series {
    std::vector<std::int64_t> step;
    std::vector<double> time, value;
  };
  Series read_observable(const std::string& name) const;

  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Content check (HDF5 signature + /h5md group); false for missing or unreadable files. A file in
// SWMR mode (a running or killed H5mdWriter's) is looked into by SWMR reading; one locked by a
// writer that has not started SWMR writing counts as H5MD (H5mdReader then reports the lock).
bool is_h5md_file(const std::string& path);

// Whether the file starts with HDF5's 8-byte signature (where our writers and most others put the
// superblock); false for a file that cannot be read. Says nothing of whether HDF5 can open it.
bool has_hdf5_signature(const std::string& path);

}  // namespace mm::coarse
