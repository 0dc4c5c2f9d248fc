#pragma once
// Private state of H5mdWriter, shared by h5md_writer.cpp (new files) and h5md_writer_resume.cpp
// (continuing a file after a restart). Not part of the public API.

#include "coarse/io/h5md_schema.hpp"
#include "coarse/io/h5md_writer.hpp"
#include "coarse/io/hdf5_handles.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>
#include <unordered_set>
#include <vector>

namespace mm::coarse {

namespace h5md {

// An H5MD time-dependent element: a group holding step [frames], time [frames], value [frames,...].
struct TimeSeries {
  h5::Hid group;
  h5::RowDataset step, time, value;

  void create(hid_t parent, const std::string& name, hid_t file_type, hid_t mem_type,
              std::vector<hsize_t> row_dims, std::size_t chunk_bytes, int gzip,
              const std::string& file, const std::string& path) {
    group = h5::create_group(parent, name, file, 3);
    value = h5::RowDataset::create(group.get(), "value", file_type, mem_type, std::move(row_dims),
                                   chunk_bytes, gzip, file, path + "/value");
    step = h5::RowDataset::create(group.get(), "step", H5T_STD_I64LE, H5T_NATIVE_INT64, {},
                                  kSeriesChunkBytes, 0, file, path + "/step");
    time = h5::RowDataset::create(group.get(), "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {},
                                  kSeriesChunkBytes, 0, file, path + "/time");
  }
  void open(hid_t parent, const std::string& name, hid_t mem_type, const std::string& file,
            const std::string& path) {
    group = h5::open_group(parent, name, file);
    value = h5::RowDataset::open(group.get(), "value", mem_type, file, path + "/value");
    step = h5::RowDataset::open(group.get(), "step", H5T_NATIVE_INT64, file, path + "/step");
    time = h5::RowDataset::open(group.get(), "time", H5T_NATIVE_DOUBLE, file, path + "/time");
  }
  hsize_t rows() const { return std::min({value.rows(), step.rows(), time.rows()}); }
  void truncate(hsize_t n) {
    value.truncate(n);
    step.truncate(n);
    time.truncate(n);
  }
  // value first: a reader takes the shortest of the three as the frame count.
  void append(std::int64_t s, double t, const void* data) {
    value.append(data, 1);
    step.append(&s, 1);
    time.append(&t, 1);
  }
};

}  // namespace h5md

struct H5mdWriter::Impl {
  std::string path;
  H5mdWriterOptions opt;
  h5::WriterLock lock;  // before `file`: released after HDF5 closed the file
  h5::Hid file;
  h5::Hid particles_all;  // /particles/all, carries the complete_frames mark
  std::size_t frames = 0;

  // SWMR writing (docs/trajectory-format.md, "Crash safety"): started when the file is created;
  // off for a resumed file of the older format (superblock 2), which HDF5 cannot write so.
  bool swmr = false;
  // Objects created since the last flush, in creation order (absolute paths): in SWMR mode they
  // are written out, children first, before the flush that writes the links naming them.
  std::vector<std::string> created;

  // Fixed by the first frame.
  std::vector<std::int64_t> ids;
  std::unordered_set<std::int64_t> id_set;  // for checking contact ids
  std::vector<double> radius, mass;
  std::vector<int> types;  // empty when the file has no species
  bool has_velocity = false, has_angular_velocity = false, has_contacts = false;
  h5md::TimeSeries position, velocity, angular_velocity, box_edges, box_offset, box_tilt;

  // Contacts: per-frame bookkeeping plus flat column arrays.
  h5::Hid contacts_group;
  h5::RowDataset c_step, c_time, c_count, c_offset, c_id_i, c_id_j, c_force;
  bool contact_columns_fixed = false;
  std::map<std::string, h5::RowDataset> c_optional;  // present optional columns, by name
  std::int64_t contacts_total = 0;

  // Observables, fixed by the first call.
  h5::Hid observables_group;
  std::map<std::string, h5md::TimeSeries> observables;

  [[noreturn]] void frame_error(const Snapshot& s, const std::string& what) const {
    throw std::runtime_error(path + ": frame " + std::to_string(frames) + " (step " +
                             std::to_string(s.step) +
                             (s.source.empty() ? "" : ", from " + s.source) + "): " + what);
  }

  void validate(const Snapshot& s) const;
  void create_layout(const Snapshot& s);
  void fix_contact_columns(const Contacts& c);
  void write_contacts(const Snapshot& s);
  void write_particles(const Snapshot& s);
  void mark_complete();
  void flush_file(bool closing);
  void reopen(std::int64_t after_step);  // h5md_writer_resume.cpp
  bool has_layout() const { return particles_all.valid(); }
};

}  // namespace mm::coarse
