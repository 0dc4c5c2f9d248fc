#pragma once
// Writes micromacro's one trajectory schema: H5MD 1.1 particles, plus our documented extensions
// for the box offset/tilt, per-frame contact lists and scalar observables
// (docs/trajectory-format.md). The engine writes through this; converters from other formats too.

#include "coarse/snapshot.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace mm::coarse {

struct H5mdWriterOptions {
  std::string creator = "micromacro", creator_version = "0.1.0", author = "micromacro user";
  bool overwrite = false;  // refuse to overwrite an existing file unless true (error names the file)
  bool write_velocity = true, write_angular_velocity = true, write_contacts = true;
  int gzip_level = 0;  // 0: no compression (fastest); 1..9: shuffle + deflate on time series
};

class H5mdWriter {
 public:
  H5mdWriter(const std::string& path, const H5mdWriterOptions& options = {});
  H5mdWriter(H5mdWriter&&) noexcept;
  H5mdWriter& operator=(H5mdWriter&&) noexcept;
  ~H5mdWriter();  // closes; errors at this point are swallowed (call close() to see them)

  // Appends one frame. Particle count and ids must be the same in every frame (error otherwise).
  // radius, mass, id (and type as `species`) are written once, from the first frame, which also
  // fixes which optional fields are recorded (velocity, angular velocity, contacts).
  void append(const Snapshot& s);
  // Appends one row of scalar observables (/observables/<name> with step/time/value).
  // The set of names is fixed by the first call.
  void append_observables(std::int64_t step, double time,
                          const std::vector<std::pair<std::string, double>>& values);
  // Makes everything appended so far survive the process: a kill at any later moment, inside a
  // later flush() too, leaves a file that opens with at least these frames and observable rows
  // (docs/trajectory-format.md, "Crash safety"). A kill inside this flush() leaves those of the
  // previous one.
  void flush();
  // Closes the file now, reporting HDF5 errors; further calls throw.
  void close();

  // Continues a file written by H5mdWriter, for a run resumed from a checkpoint at `step`: frames
  // and observable rows with a later step (or not completed by the file's last flush) are dropped,
  // then append() goes on. The particle set and recorded fields are those of the file; of the
  // options only gzip_level (for datasets created later) applies.
  static H5mdWriter resume(const std::string& path, std::int64_t step,
                           const H5mdWriterOptions& options = {});

  std::size_t frames_written() const;  // frames in the file (kept ones included after resume)
  const std::string& path() const;

 private:
  struct Impl;
  explicit H5mdWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace mm::coarse
