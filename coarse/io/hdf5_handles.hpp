#pragma once
// Private helpers of the H5MD writer and reader: RAII ownership of HDF5 ids, HDF5 failures turned
// into std::runtime_error naming the file and the object, and the few dataset operations the
// trajectory schema needs (extendable row datasets, row-range reads, attributes).
// Not part of the public API of coarse/io.

#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace mm::coarse::h5 {

// Owns one HDF5 id and closes it with the matching H5?close function.
class Hid {
 public:
  using Closer = herr_t (*)(hid_t);
  Hid() = default;
  Hid(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  Hid(Hid&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = H5I_INVALID_HID; }
  Hid& operator=(Hid&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      closer_ = o.closer_;
      o.id_ = H5I_INVALID_HID;
    }
    return *this;
  }
  ~Hid() { reset(); }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset() {
    if (id_ >= 0 && closer_) closer_(id_);
    id_ = H5I_INVALID_HID;
  }
  // Closes now and reports whether HDF5 succeeded (the destructor cannot report).
  bool close() {
    const bool ok = id_ < 0 || !closer_ || closer_(id_) >= 0;
    id_ = H5I_INVALID_HID;
    return ok;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// Silences HDF5's automatic error-stack printing for its lifetime; restores the previous handler.
class QuietErrors {
 public:
  QuietErrors();
  ~QuietErrors();
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// The innermost description on HDF5's error stack ("" when empty); does not clear the stack.
std::string innermost_error();
// "<file>: <what>" plus the innermost HDF5 error description when the stack has one.
[[noreturn]] void fail(const std::string& file, const std::string& what);
// Throws through fail() when an HDF5 call returned a negative id/status.
inline hid_t check(hid_t id, const std::string& file, const std::string& what) {
  if (id < 0) fail(file, what);
  return id;
}

// True when every component of the slash-separated path exists below loc.
bool path_exists(hid_t loc, const std::string& path);
// The object type at path (H5O_TYPE_GROUP / H5O_TYPE_DATASET) or H5O_TYPE_UNKNOWN when absent.
H5O_type_t object_type(hid_t loc, const std::string& path);

// File-access properties of a writer that must survive being killed: the HDF5 1.10 file format
// (superblock 3, extensible-array chunk indexes: what SWMR writing needs; readable by HDF5 >= 1.10
// and h5py), and a metadata cache that never evicts (so metadata reaches the disk only at a
// flush) and never resizes itself (HDF5 requires that for disabled evictions).
// reopen_killed: also clear the superblock's "open for write" flags that a killed writer leaves
// (what `h5clear -s` does, through the same HDF5 property), to continue such a file.
Hid crash_safe_file_access(const std::string& file, bool reopen_killed = false);

// An advisory lock (Linux open-file-description lock) held by a writer for its file's lifetime.
// A SWMR writer does not keep HDF5's own file lock, so this is what stops a second writer from
// truncating, resuming or overwriting a file that a live process is still writing. Not taken when
// HDF5_USE_FILE_LOCKING=FALSE (as HDF5 itself), nor on file systems without such locks.
class WriterLock {
 public:
  WriterLock() = default;
  // Throws "<file>: is open for writing by another process" when a live writer holds the lock.
  static WriterLock acquire(const std::string& file);
  WriterLock(WriterLock&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  WriterLock& operator=(WriterLock&& o) noexcept;
  WriterLock(const WriterLock&) = delete;
  WriterLock& operator=(const WriterLock&) = delete;
  ~WriterLock() { release(); }
  void release();

 private:
  int fd_ = -1;
};

// Groups are created with compact link storage (links inside the group's object header, room
// for est_links of them reserved up front): adding a link later rewrites that one header instead
// of a fractal heap and a B-tree, which a flush could leave half written.
// Opens a file read-only (a negative id on failure, HDF5's error stack telling why). A file whose
// superblock says "open for write" — a SWMR writer's, live or killed — is opened for SWMR
// reading, the one way HDF5 opens it: that shows the state of the writer's last completed
// flush, or a state between it and the next (docs/trajectory-format.md, "Crash safety").
hid_t open_for_reading(const std::string& path);

Hid create_group(hid_t loc, const std::string& name, const std::string& file,
                 unsigned est_links = 4);
Hid open_group(hid_t loc, const std::string& path, const std::string& file);
Hid open_dataset(hid_t loc, const std::string& path, const std::string& file);
// Names of the direct children of a group, in creation/name order.
std::vector<std::string> child_names(hid_t group, const std::string& file, const std::string& path);

void write_attr_ints(hid_t obj, const std::string& name, const std::vector<int>& values,
                     const std::string& file);
void write_attr_int(hid_t obj, const std::string& name, int value, const std::string& file);
// Creates or overwrites a scalar int64 attribute (same size: HDF5 rewrites it in place).
void set_attr_i64(hid_t obj, const std::string& name, std::int64_t value, const std::string& file);
void write_attr_string(hid_t obj, const std::string& name, const std::string& value,
                       const std::string& file);
void write_attr_strings(hid_t obj, const std::string& name, const std::vector<std::string>& values,
                        const std::string& file);
// Reads a string or string-array attribute (fixed or variable length); empty when absent.
std::vector<std::string> read_attr_strings(hid_t obj, const std::string& name,
                                           const std::string& file);

// Reads a scalar numeric attribute as mem_type into buf; false when the attribute is absent.
bool read_attr_scalar(hid_t obj, const std::string& name, hid_t mem_type, void* buf,
                      const std::string& file);

// A fixed-size dataset of n rows with the given trailing dimensions, written in one go.
void write_fixed(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
                 std::vector<hsize_t> dims, const void* data, const std::string& file);

// A dataset with an unlimited first dimension that grows by whole rows.
class RowDataset {
 public:
  RowDataset() = default;
  // row_dims: the dimensions of one row (empty for a scalar per row). chunk_bytes: target size of
  // one chunk; the chunk holds as many rows as fit (at least one row, or a split row if huge).
  static RowDataset create(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
                           std::vector<hsize_t> row_dims, std::size_t chunk_bytes, int gzip_level,
                           const std::string& file, const std::string& path);
  // Opens an existing extendable dataset (to continue a file); its rows are those on disk.
  static RowDataset open(hid_t loc, const std::string& name, hid_t mem_type,
                         const std::string& file, const std::string& path);
  // Appends n rows from contiguous memory of mem_type.
  void append(const void* data, hsize_t n);
  // Drops the rows from n on (n <= rows()).
  void truncate(hsize_t n);
  // Reads rows [first, first+n) into buf (mem_type).
  void read(hsize_t first, hsize_t n, void* buf) const;
  hsize_t rows() const { return rows_; }
  bool valid() const { return ds_.valid(); }
  hid_t id() const { return ds_.get(); }
  const std::vector<hsize_t>& row_dims() const { return row_dims_; }

 private:
  Hid ds_;
  hid_t mem_type_ = H5I_INVALID_HID;
  std::vector<hsize_t> row_dims_;
  hsize_t rows_ = 0;
  std::string file_, path_;
};

// Shape of an open dataset.
std::vector<hsize_t> dims_of(hid_t ds, const std::string& file, const std::string& path);
// Reads rows [first, first+n) of a dataset (all trailing dimensions) into buf, as mem_type.
void read_rows(hid_t ds, hid_t mem_type, hsize_t first, hsize_t n, void* buf,
               const std::string& file, const std::string& path);
// Throws unless reading `count` items of `item_bytes` from this dataset is plausible for its
// stored size: a hostile header could declare huge extents backed by no data (or sizes whose
// product overflows). Deflate cannot compress beyond ~1032:1.
void check_read_size(hid_t ds, std::uint64_t count, std::uint64_t item_bytes,
                     const std::string& file, const std::string& path);

}  // namespace mm::coarse::h5
