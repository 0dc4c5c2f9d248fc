#include "coarse/io/hdf5_handles.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>

#include <fcntl.h>
#include <unistd.h>

namespace mm::coarse::h5 {

QuietErrors::QuietErrors() {
  H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}
QuietErrors::~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

namespace {

// Keeps the most specific description on the stack (walking upward starts at the failure point).
herr_t first_error(unsigned n, const H5E_error2_t* err, void* client) {
  auto* out = static_cast<std::string*>(client);
  if (n == 0 && err && err->desc) *out = err->desc;
  return 0;
}

}  // namespace

// A failed system call's description runs over several lines ("file write failed: time = ...,
// filename = ..., errno = 28, error message = 'No space left on device', buf = ..."): kept as
// its first words and the system's message.
std::string shortened(const std::string& detail) {
  const std::string key = "error message = '";
  const std::size_t at = detail.find(key), end = at == std::string::npos ? at : detail.find('\'', at + key.size());
  if (end == std::string::npos) return detail;
  const std::size_t head = detail.find_first_of(":\n");
  return detail.substr(0, head) + ": " + detail.substr(at + key.size(), end - at - key.size());
}

std::string innermost_error() {
  std::string detail;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, first_error, &detail);
  return shortened(detail);
}

void fail(const std::string& file, const std::string& what) {
  const std::string detail = innermost_error();
  H5Eclear2(H5E_DEFAULT);
  std::string msg = file + ": " + what;
  if (!detail.empty()) msg += " (HDF5: " + detail + ")";
  throw std::runtime_error(msg);
}

bool path_exists(hid_t loc, const std::string& path) {
  std::size_t pos = 0;
  while (pos <= path.size()) {
    std::size_t next = path.find('/', pos);
    if (next == std::string::npos) next = path.size();
    if (next > pos) {
      const std::string prefix = path.substr(0, next);
      if (H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
      // An intermediate component must be a group for the next lookup to be valid.
      if (next < path.size()) {
        H5O_info_t info;
        if (H5Oget_info_by_name(loc, prefix.c_str(), &info, H5P_DEFAULT) < 0 ||
            info.type != H5O_TYPE_GROUP)
          return false;
      }
    }
    pos = next + 1;
  }
  return true;
}

H5O_type_t object_type(hid_t loc, const std::string& path) {
  if (!path_exists(loc, path)) return H5O_TYPE_UNKNOWN;
  H5O_info_t info;
  if (H5Oget_info_by_name(loc, path.c_str(), &info, H5P_DEFAULT) < 0) return H5O_TYPE_UNKNOWN;
  return info.type;
}

Hid crash_safe_file_access(const std::string& file, bool reopen_killed) {
  Hid fapl(check(H5Pcreate(H5P_FILE_ACCESS), file, "cannot make file access properties"), H5Pclose);
  // Pinned to the 1.10 format (not "latest"), so that a newer HDF5 keeps writing files that
  // HDF5 1.10 and h5py read.
  check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_V110), file,
        "cannot select the HDF5 1.10 file format");
  // Every object starts on a 4 KiB page: a metadata entry of at most 4 KiB (object headers, the
  // chunk indexes' headers, index blocks and smaller data blocks) is then written by a pwrite
  // within one page, which a SIGKILL cannot tear (Linux checks for a fatal signal between the
  // pages of a write, so a write across a page boundary can stop half done). Costs ~0.6 % of the
  // file for engine-sized frames (docs/trajectory-format.md).
  check(H5Pset_alignment(fapl.get(), 1, 4096), file, "cannot set the file's alignment");
  if (reopen_killed) {
    // HDF5's private property behind `h5clear -s` (and h5clear's own name for it). Where a future
    // HDF5 lacks it, opening a killed writer's file fails with HDF5's "use h5clear" message.
    hbool_t clear = true;
    if (H5Pexist(fapl.get(), "clear_status_flags") > 0)
      H5Pset(fapl.get(), "clear_status_flags", &clear);
    H5Eclear2(H5E_DEFAULT);
  }
  H5AC_cache_config_t config;
  config.version = H5AC__CURR_CACHE_CONFIG_VERSION;
  if (H5Pget_mdc_config(fapl.get(), &config) < 0)
    throw std::runtime_error(file + ": cannot read the metadata cache configuration");
  config.evictions_enabled = false;
  config.incr_mode = H5C_incr__off;
  config.flash_incr_mode = H5C_flash_incr__off;
  config.decr_mode = H5C_decr__off;
  if (H5Pset_mdc_config(fapl.get(), &config) < 0)
    throw std::runtime_error(file + ": cannot configure the metadata cache");
  return fapl;
}

hid_t open_for_reading(const std::string& path) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f >= 0 || innermost_error().find("already open for") == std::string::npos) return f;
  H5Eclear2(H5E_DEFAULT);
  return H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, H5P_DEFAULT);
}

WriterLock& WriterLock::operator=(WriterLock&& o) noexcept {
  if (this != &o) {
    release();
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

void WriterLock::release() {
  if (fd_ >= 0) ::close(fd_);  // closing the description releases its lock
  fd_ = -1;
}

WriterLock WriterLock::acquire(const std::string& file) {
  WriterLock lock;
  const char* env = std::getenv("HDF5_USE_FILE_LOCKING");
  if (env && std::strcmp(env, "FALSE") == 0) return lock;
  const int fd = ::open(file.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return lock;  // the HDF5 open that follows reports what is wrong with the file
  struct flock fl {};
  fl.l_type = F_WRLCK;
  fl.l_whence = SEEK_SET;  // l_start = l_len = 0: the whole file
  if (::fcntl(fd, F_OFD_SETLK, &fl) == 0) {
    lock.fd_ = fd;
    return lock;
  }
  const int err = errno;
  ::close(fd);
  if (err == EAGAIN || err == EACCES)
    throw std::runtime_error(file + ": is open for writing by another process (a running "
                             "micromacro writer holds its lock); wait until it ends");
  return lock;  // no such locks here (ENOLCK, EINVAL): go on without, as HDF5 would
}

Hid create_group(hid_t loc, const std::string& name, const std::string& file, unsigned est_links) {
  Hid gcpl(check(H5Pcreate(H5P_GROUP_CREATE), file, "cannot make group properties"), H5Pclose);
  // Compact up to 1000 links (each ~20 bytes + name), so that no group turns into dense storage.
  check(H5Pset_link_phase_change(gcpl.get(), 1000, 999), file, "cannot set link storage of " + name);
  check(H5Pset_est_link_info(gcpl.get(), std::max(est_links, 1u), 24), file,
        "cannot set link storage of " + name);
  return Hid(check(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), file,
                   "cannot create group " + name),
             H5Gclose);
}

Hid open_group(hid_t loc, const std::string& path, const std::string& file) {
  if (object_type(loc, path) != H5O_TYPE_GROUP) fail(file, "missing group " + path);
  return Hid(check(H5Gopen2(loc, path.c_str(), H5P_DEFAULT), file, "cannot open group " + path),
             H5Gclose);
}

Hid open_dataset(hid_t loc, const std::string& path, const std::string& file) {
  if (object_type(loc, path) != H5O_TYPE_DATASET) fail(file, "missing " + path);
  return Hid(check(H5Dopen2(loc, path.c_str(), H5P_DEFAULT), file, "cannot open " + path),
             H5Dclose);
}

namespace {
herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* client) {
  static_cast<std::vector<std::string>*>(client)->emplace_back(name);
  return 0;
}
}  // namespace

std::vector<std::string> child_names(hid_t group, const std::string& file,
                                     const std::string& path) {
  std::vector<std::string> names;
  hsize_t idx = 0;
  if (H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, &idx, collect_name, &names) < 0)
    fail(file, "cannot list group " + path);
  return names;
}

namespace {

void write_attr(hid_t obj, const std::string& name, hid_t type, const std::vector<hsize_t>& dims,
                const void* data, const std::string& file) {
  Hid space(check(dims.empty() ? H5Screate(H5S_SCALAR)
                               : H5Screate_simple(int(dims.size()), dims.data(), nullptr),
                  file, "cannot make dataspace for attribute " + name),
            H5Sclose);
  Hid attr(check(H5Acreate2(obj, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT), file,
                 "cannot create attribute " + name),
           H5Aclose);
  if (H5Awrite(attr.get(), type, data) < 0) fail(file, "cannot write attribute " + name);
}

// Fixed-length, null-terminated ASCII string type of the given length (h5py reads it as bytes).
Hid string_type(std::size_t len, const std::string& file) {
  Hid t(check(H5Tcopy(H5T_C_S1), file, "cannot make string type"), H5Tclose);
  if (H5Tset_size(t.get(), std::max<std::size_t>(len, 1)) < 0 ||
      H5Tset_strpad(t.get(), H5T_STR_NULLTERM) < 0)
    fail(file, "cannot make string type");
  return t;
}

}  // namespace

void write_attr_ints(hid_t obj, const std::string& name, const std::vector<int>& values,
                     const std::string& file) {
  write_attr(obj, name, H5T_NATIVE_INT, {values.size()}, values.data(), file);
}

void write_attr_int(hid_t obj, const std::string& name, int value, const std::string& file) {
  write_attr(obj, name, H5T_NATIVE_INT, {}, &value, file);
}

void set_attr_i64(hid_t obj, const std::string& name, std::int64_t value, const std::string& file) {
  if (H5Aexists(obj, name.c_str()) <= 0) {
    write_attr(obj, name, H5T_NATIVE_INT64, {}, &value, file);
    return;
  }
  Hid attr(check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), file, "cannot open attribute " + name),
           H5Aclose);
  if (H5Awrite(attr.get(), H5T_NATIVE_INT64, &value) < 0) fail(file, "cannot write attribute " + name);
}

void write_attr_string(hid_t obj, const std::string& name, const std::string& value,
                       const std::string& file) {
  Hid t = string_type(value.size() + 1, file);
  std::vector<char> buf(value.size() + 1, '\0');
  std::memcpy(buf.data(), value.data(), value.size());
  write_attr(obj, name, t.get(), {}, buf.data(), file);
}

void write_attr_strings(hid_t obj, const std::string& name, const std::vector<std::string>& values,
                        const std::string& file) {
  std::size_t len = 1;
  for (const auto& v : values) len = std::max(len, v.size() + 1);
  Hid t = string_type(len, file);
  std::vector<char> buf(len * values.size(), '\0');
  for (std::size_t i = 0; i < values.size(); ++i)
    std::memcpy(buf.data() + i * len, values[i].data(), values[i].size());
  write_attr(obj, name, t.get(), {values.size()}, buf.data(), file);
}

std::vector<std::string> read_attr_strings(hid_t obj, const std::string& name,
                                           const std::string& file) {
  if (H5Aexists(obj, name.c_str()) <= 0) return {};
  Hid attr(check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), file, "cannot open attribute " + name),
           H5Aclose);
  Hid ftype(check(H5Aget_type(attr.get()), file, "cannot type attribute " + name), H5Tclose);
  if (H5Tget_class(ftype.get()) != H5T_STRING) fail(file, "attribute " + name + " is not a string");
  Hid space(check(H5Aget_space(attr.get()), file, "cannot read attribute " + name), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0 || n > 4096) fail(file, "attribute " + name + " has an implausible size");
  std::vector<std::string> out;
  if (H5Tis_variable_str(ftype.get()) > 0) {
    Hid mtype(check(H5Tcopy(H5T_C_S1), file, "cannot make string type"), H5Tclose);
    H5Tset_size(mtype.get(), H5T_VARIABLE);
    std::vector<char*> ptrs(std::size_t(n), nullptr);
    if (H5Aread(attr.get(), mtype.get(), ptrs.data()) < 0) fail(file, "cannot read attribute " + name);
    for (char* p : ptrs) out.emplace_back(p ? p : "");
    H5Dvlen_reclaim(mtype.get(), space.get(), H5P_DEFAULT, ptrs.data());
  } else {
    const std::size_t len = H5Tget_size(ftype.get());
    if (len == 0 || len > 65536) fail(file, "attribute " + name + " has an implausible size");
    Hid mtype = string_type(len, file);
    std::vector<char> buf(len * std::size_t(n) + 1, '\0');
    if (H5Aread(attr.get(), mtype.get(), buf.data()) < 0) fail(file, "cannot read attribute " + name);
    for (hssize_t i = 0; i < n; ++i) {
      const char* p = buf.data() + std::size_t(i) * len;
      out.emplace_back(p, strnlen(p, len));
    }
  }
  return out;
}

bool read_attr_scalar(hid_t obj, const std::string& name, hid_t mem_type, void* buf,
                      const std::string& file) {
  if (H5Aexists(obj, name.c_str()) <= 0) return false;
  Hid attr(check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), file, "cannot open attribute " + name),
           H5Aclose);
  Hid space(check(H5Aget_space(attr.get()), file, "cannot read attribute " + name), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1)
    fail(file, "attribute " + name + " must be a single number");
  if (H5Aread(attr.get(), mem_type, buf) < 0) fail(file, "cannot read attribute " + name);
  return true;
}

void write_fixed(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
                 std::vector<hsize_t> dims, const void* data, const std::string& file) {
  Hid space(check(H5Screate_simple(int(dims.size()), dims.data(), nullptr), file,
                  "cannot make dataspace for " + name),
            H5Sclose);
  Hid ds(check(H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                          H5P_DEFAULT),
               file, "cannot create dataset " + name),
         H5Dclose);
  if (H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail(file, "cannot write dataset " + name);
}

namespace {
// A cache that holds a few chunks, evicting fully written chunks first (w0 = 1): appends then
// write each chunk once.
Hid append_access(std::size_t chunk_bytes, const std::string& file, const std::string& path) {
  Hid dapl(check(H5Pcreate(H5P_DATASET_ACCESS), file, "cannot make properties for " + path),
           H5Pclose);
  check(H5Pset_chunk_cache(dapl.get(), 1031, std::max<std::size_t>(1 << 20, 4 * chunk_bytes), 1.0),
        file, "cannot set chunk cache of " + path);
  return dapl;
}
}  // namespace

RowDataset RowDataset::create(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
                              std::vector<hsize_t> row_dims, std::size_t chunk_bytes,
                              int gzip_level, const std::string& file, const std::string& path) {
  const int rank = int(row_dims.size()) + 1;
  std::vector<hsize_t> dims(std::size_t(rank), 0), maxdims(std::size_t(rank), 0);
  maxdims[0] = H5S_UNLIMITED;
  for (std::size_t k = 0; k < row_dims.size(); ++k) dims[k + 1] = maxdims[k + 1] = row_dims[k];

  // Chunk: whole rows while a row fits in chunk_bytes, otherwise one row split along its first
  // dimension (e.g. a frame of more than ~40000 particles).
  const std::size_t elem = H5Tget_size(file_type);
  const std::size_t inner = std::accumulate(row_dims.begin() + (row_dims.empty() ? 0 : 1),
                                            row_dims.end(), std::size_t(1),
                                            [](std::size_t a, hsize_t b) { return a * b; }) * elem;
  const std::size_t row_bytes = row_dims.empty() ? elem : inner * row_dims[0];
  std::vector<hsize_t> chunk = dims;
  if (row_bytes <= chunk_bytes) {
    chunk[0] = std::max<hsize_t>(1, chunk_bytes / row_bytes);
  } else {
    chunk[0] = 1;
    chunk[1] = std::max<hsize_t>(1, chunk_bytes / inner);
  }
  for (std::size_t k = 1; k < chunk.size(); ++k) chunk[k] = std::max<hsize_t>(1, chunk[k]);

  Hid space(check(H5Screate_simple(rank, dims.data(), maxdims.data()), file,
                  "cannot make dataspace for " + path),
            H5Sclose);
  Hid dcpl(check(H5Pcreate(H5P_DATASET_CREATE), file, "cannot make properties for " + path),
           H5Pclose);
  check(H5Pset_chunk(dcpl.get(), rank, chunk.data()), file, "cannot set chunks of " + path);
  if (gzip_level > 0) {
    check(H5Pset_shuffle(dcpl.get()), file, "cannot set shuffle filter of " + path);
    check(H5Pset_deflate(dcpl.get(), unsigned(std::min(gzip_level, 9))), file,
          "cannot set gzip filter of " + path);
  }
  std::size_t chunk_total = elem;
  for (hsize_t c : chunk) chunk_total *= c;
  Hid dapl = append_access(chunk_total, file, path);

  RowDataset d;
  d.ds_ = Hid(check(H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(),
                               dapl.get()),
                    file, "cannot create dataset " + path),
              H5Dclose);
  d.mem_type_ = mem_type;
  d.row_dims_ = std::move(row_dims);
  d.file_ = file;
  d.path_ = path;
  return d;
}

RowDataset RowDataset::open(hid_t loc, const std::string& name, hid_t mem_type,
                            const std::string& file, const std::string& path) {
  if (object_type(loc, name) != H5O_TYPE_DATASET) fail(file, "missing " + path);
  Hid probe(check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), file, "cannot open " + path), H5Dclose);
  Hid dcpl(check(H5Dget_create_plist(probe.get()), file, "cannot inspect " + path), H5Pclose);
  const auto dims = dims_of(probe.get(), file, path);
  if (dims.empty() || H5Pget_layout(dcpl.get()) != H5D_CHUNKED)
    fail(file, path + " is not an extendable dataset (not written by H5mdWriter?)");
  std::vector<hsize_t> chunk(dims.size());
  H5Pget_chunk(dcpl.get(), int(chunk.size()), chunk.data());
  Hid ftype(check(H5Dget_type(probe.get()), file, "cannot inspect " + path), H5Tclose);
  std::size_t chunk_total = H5Tget_size(ftype.get());
  for (hsize_t c : chunk) chunk_total *= c;
  probe.reset();
  Hid dapl = append_access(chunk_total, file, path);
  RowDataset d;
  d.ds_ = Hid(check(H5Dopen2(loc, name.c_str(), dapl.get()), file, "cannot open " + path), H5Dclose);
  d.mem_type_ = mem_type;
  d.row_dims_.assign(dims.begin() + 1, dims.end());
  d.rows_ = dims[0];
  d.file_ = file;
  d.path_ = path;
  return d;
}

void RowDataset::truncate(hsize_t n) {
  if (n >= rows_) return;
  std::vector<hsize_t> dims{n};
  dims.insert(dims.end(), row_dims_.begin(), row_dims_.end());
  if (H5Dset_extent(ds_.get(), dims.data()) < 0) fail(file_, "cannot shrink " + path_);
  rows_ = n;
}

void RowDataset::read(hsize_t first, hsize_t n, void* buf) const {
  read_rows(ds_.get(), mem_type_, first, n, buf, file_, path_);
}

void RowDataset::append(const void* data, hsize_t n) {
  if (n == 0) return;
  std::vector<hsize_t> dims{rows_ + n}, start{rows_}, count{n};
  for (hsize_t r : row_dims_) {
    dims.push_back(r);
    start.push_back(0);
    count.push_back(r);
  }
  if (H5Dset_extent(ds_.get(), dims.data()) < 0) fail(file_, "cannot extend " + path_);
  Hid fspace(check(H5Dget_space(ds_.get()), file_, "cannot get dataspace of " + path_), H5Sclose);
  if (H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                          nullptr) < 0)
    fail(file_, "cannot select rows of " + path_);
  Hid mspace(check(H5Screate_simple(int(count.size()), count.data(), nullptr), file_,
                   "cannot make memory dataspace for " + path_),
             H5Sclose);
  if (H5Dwrite(ds_.get(), mem_type_, mspace.get(), fspace.get(), H5P_DEFAULT, data) < 0)
    fail(file_, "cannot write " + path_);
  rows_ += n;
}

std::vector<hsize_t> dims_of(hid_t ds, const std::string& file, const std::string& path) {
  Hid space(check(H5Dget_space(ds), file, "cannot get dataspace of " + path), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0 || rank > 8) fail(file, "bad rank of " + path);
  std::vector<hsize_t> dims(std::size_t(rank), 0);
  if (rank > 0 && H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0)
    fail(file, "cannot get dimensions of " + path);
  return dims;
}

void read_rows(hid_t ds, hid_t mem_type, hsize_t first, hsize_t n, void* buf,
               const std::string& file, const std::string& path) {
  if (n == 0) return;
  const std::vector<hsize_t> dims = dims_of(ds, file, path);
  if (dims.empty() || first + n > dims[0] || first + n < first)
    fail(file, "rows out of range in " + path);
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = first;
  count[0] = n;
  Hid fspace(check(H5Dget_space(ds), file, "cannot get dataspace of " + path), H5Sclose);
  if (H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                          nullptr) < 0)
    fail(file, "cannot select rows of " + path);
  Hid mspace(check(H5Screate_simple(int(count.size()), count.data(), nullptr), file,
                   "cannot make memory dataspace for " + path),
             H5Sclose);
  if (H5Dread(ds, mem_type, mspace.get(), fspace.get(), H5P_DEFAULT, buf) < 0)
    fail(file, "cannot read " + path + " (file corrupt or truncated?)");
}

void check_read_size(hid_t ds, std::uint64_t count, std::uint64_t item_bytes,
                     const std::string& file, const std::string& path) {
  if (item_bytes != 0 && count > std::numeric_limits<std::uint64_t>::max() / item_bytes)
    fail(file, path + " declares an impossible size (corrupt file)");
  const std::uint64_t bytes = count * item_bytes;
  const hsize_t stored = H5Dget_storage_size(ds);
  if (bytes > (1u << 20) && bytes / 1032 > stored)
    fail(file, path + " declares " + std::to_string(bytes) + " bytes but stores only " +
                   std::to_string(stored) + " (corrupt file)");
}

}  // namespace mm::coarse::h5
