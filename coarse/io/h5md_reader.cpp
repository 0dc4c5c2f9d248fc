#include "coarse/io/h5md_reader.hpp"

#include "coarse/io/h5md_schema.hpp"
#include "coarse/io/hdf5_handles.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <type_traits>

namespace mm::coarse {

using h5::Hid;

namespace {

std::size_t product(const std::vector<hsize_t>& d, std::size_t from) {
  std::size_t p = 1;
  for (std::size_t k = from; k < d.size(); ++k) p *= std::size_t(d[k]);
  return p;
}

}  // namespace

struct H5mdReader::Impl {
  std::string path;
  Hid file;
  std::size_t frames = 0, n = 0;
  std::vector<std::int64_t> ids;
  std::array<bool, 3> periodic{true, true, true};
  bool contacts = false;

  [[noreturn]] void fail(const std::string& what) const { h5::fail(path, what); }

  // Rows in the first dimension of a dataset.
  hsize_t rows(const std::string& p) const {
    Hid ds = h5::open_dataset(file.get(), p, path);
    const auto d = h5::dims_of(ds.get(), path, p);
    if (d.empty()) fail(p + " is a scalar, expected one row per frame");
    return d[0];
  }

  // Reads the elements of one frame of an H5MD element: a time-independent dataset (the whole of
  // it) or a time-dependent group (row `frame` of its value). `elems` is the expected size.
  void read_element(const std::string& p, std::size_t frame, hid_t mtype, std::size_t elems,
                    std::size_t elem_bytes, void* buf) const {
    const H5O_type_t t = h5::object_type(file.get(), p);
    if (t == H5O_TYPE_DATASET) {
      Hid ds = h5::open_dataset(file.get(), p, path);
      const auto d = h5::dims_of(ds.get(), path, p);
      if (d.empty() || product(d, 0) != elems)
        fail(p + " has " + std::to_string(product(d, 0)) + " elements, expected " +
             std::to_string(elems));
      h5::check_read_size(ds.get(), elems, elem_bytes, path, p);
      h5::read_rows(ds.get(), mtype, 0, d[0], buf, path, p);
    } else if (t == H5O_TYPE_GROUP) {
      const std::string v = p + "/value";
      Hid ds = h5::open_dataset(file.get(), v, path);
      const auto d = h5::dims_of(ds.get(), path, v);
      if (d.size() < 2 || product(d, 1) != elems)
        fail(v + " has " + std::to_string(d.size() < 2 ? 0 : product(d, 1)) +
             " elements per frame, expected " + std::to_string(elems));
      if (frame >= d[0]) fail(v + " has no frame " + std::to_string(frame));
      h5::check_read_size(ds.get(), elems, elem_bytes, path, v);
      h5::read_rows(ds.get(), mtype, frame, 1, buf, path, v);
    } else {
      fail("missing " + p);
    }
  }

  std::vector<Vec3> read_vec3(const std::string& p, std::size_t frame, std::size_t count) const {
    std::vector<Vec3> out(count);
    read_element(p, frame, H5T_NATIVE_DOUBLE, 3 * count, sizeof(double),
                 count ? out.front().data() : nullptr);
    return out;
  }

  // Rows [first, first+count) of a flat contact column, after a bounds check against its length.
  void read_column(const std::string& p, hsize_t first, hsize_t count, std::size_t row_elems,
                   hid_t mtype, std::size_t elem_bytes, void* buf) const {
    Hid ds = h5::open_dataset(file.get(), p, path);
    const auto d = h5::dims_of(ds.get(), path, p);
    if (d.empty() || product(d, 1) != row_elems)
      fail(p + " has the wrong shape (expected " + std::to_string(row_elems) + " values per row)");
    if (first > d[0] || count > d[0] - first)
      fail(p + " has " + std::to_string(d[0]) + " rows but the frame needs rows " +
           std::to_string(first) + ".." + std::to_string(first + count) + " (corrupt contacts)");
    h5::check_read_size(ds.get(), count, row_elems * elem_bytes, path, p);
    h5::read_rows(ds.get(), mtype, first, count, buf, path, p);
  }

  // Samples [first, first+n) of an H5MD step or time dataset: one row per sample, or (H5MD 1.1
  // fixed interval) a scalar increment with an optional `offset` attribute. A missing time gives
  // NaN (H5MD makes time optional); a missing step is an error.
  template <class T>
  std::vector<T> read_sampling(const std::string& p, hid_t mtype, hsize_t first, hsize_t n) const {
    std::vector<T> out;
    if (h5::object_type(file.get(), p) != H5O_TYPE_DATASET) {
      if constexpr (std::is_floating_point_v<T>) {
        out.assign(n, std::numeric_limits<T>::quiet_NaN());
        return out;
      }
      fail("missing " + p);
    }
    Hid ds = h5::open_dataset(file.get(), p, path);
    const auto d = h5::dims_of(ds.get(), path, p);
    if (d.empty()) {
      T increment{}, offset{};
      if (H5Dread(ds.get(), mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, &increment) < 0)
        fail("cannot read " + p);
      h5::read_attr_scalar(ds.get(), "offset", mtype, &offset, path);
      out.resize(n);
      for (hsize_t k = 0; k < n; ++k) out[k] = T(offset + T(first + k) * increment);
      return out;
    }
    if (d.size() != 1) fail(p + " must be one-dimensional");
    if (first > d[0] || n > d[0] - first) fail(p + " has fewer rows than the frames read");
    h5::check_read_size(ds.get(), n, sizeof(T), path, p);
    out.resize(n);
    h5::read_rows(ds.get(), mtype, first, n, out.data(), path, p);
    return out;
  }
  std::int64_t read_scalar_i64(const std::string& p, std::size_t frame) const {
    return read_sampling<std::int64_t>(p, H5T_NATIVE_INT64, frame, 1).front();
  }
  double read_scalar_f64(const std::string& p, std::size_t frame) const {
    return read_sampling<double>(p, H5T_NATIVE_DOUBLE, frame, 1).front();
  }

  void check_frame(std::size_t frame) const {
    if (frame >= frames)
      throw std::runtime_error(path + ": frame " + std::to_string(frame) +
                               " out of range (file has " + std::to_string(frames) + " frames)");
  }
  void open();
  void count_frames();
  void check_contact_steps() const;
  Contacts read_contacts(std::size_t frame) const;
  void read_box(std::size_t frame, Box& box) const;
};

void H5mdReader::Impl::open() {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw std::runtime_error(path + ": no such file");
  if (H5Fis_hdf5(path.c_str()) <= 0) throw std::runtime_error(path + ": not a readable HDF5 file");
  const hid_t f = h5::open_for_reading(path);
  if (f < 0) {
    // HDF5 locks a file open for writing: say so rather than calling a live run's file corrupt.
    if (h5::innermost_error().find("unable to lock file") != std::string::npos)
      h5::fail(path, "is open for writing by another process (HDF5 file lock: a writer not in "
                     "SWMR mode, e.g. one continuing a file of the older format); read it after "
                     "the writer closes");
    h5::fail(path, "not a readable HDF5 file (truncated or corrupt?)");
  }
  file = Hid(f, H5Fclose);
  if (h5::object_type(f, "/h5md") != H5O_TYPE_GROUP)
    throw std::runtime_error(path + ": not an H5MD file (no /h5md group)");
  const std::string P = h5md::kParticles;
  if (h5::object_type(f, P + "/position") != H5O_TYPE_GROUP ||
      h5::object_type(f, P + "/position/value") != H5O_TYPE_DATASET)
    throw std::runtime_error(path + ": missing " + P + "/position");
  {
    const std::string v = P + "/position/value";
    Hid ds = h5::open_dataset(f, v, path);
    const auto d = h5::dims_of(ds.get(), path, v);
    if (d.size() != 3 || d[2] != 3) fail(v + " must have shape [frames, N, 3]");
    // The position of one frame must be backed by stored data before anything is sized by N.
    h5::check_read_size(ds.get(), d[1], 3 * sizeof(double), path, v);
    n = std::size_t(d[1]);
  }
  ids.resize(n);
  if (h5::object_type(f, P + "/id") != H5O_TYPE_UNKNOWN) {
    read_element(P + "/id", 0, H5T_NATIVE_INT64, n, sizeof(std::int64_t), ids.data());
  } else {
    for (std::size_t i = 0; i < n; ++i) ids[i] = std::int64_t(i);  // H5MD: id is optional
  }
  {  // contacts name particles by id: two particles of one id would make them ambiguous
    std::vector<std::int64_t> sorted = ids;
    std::sort(sorted.begin(), sorted.end());
    const auto twice = std::adjacent_find(sorted.begin(), sorted.end());
    if (twice != sorted.end()) fail(P + "/id: particle id " + std::to_string(*twice) + " appears twice");
  }
  Hid box = h5::open_group(f, h5md::kBox, path);
  const auto boundary = h5::read_attr_strings(box.get(), "boundary", path);
  if (boundary.size() != 3)
    fail(std::string(h5md::kBox) + " needs a 'boundary' attribute of 3 strings");
  for (int a = 0; a < 3; ++a) {
    if (boundary[a] != "periodic" && boundary[a] != "none")
      fail(std::string(h5md::kBox) + " boundary '" + boundary[a] + "' is not periodic/none");
    periodic[a] = boundary[a] == "periodic";
  }
  contacts = h5::object_type(f, h5md::kContacts) == H5O_TYPE_GROUP;
  count_frames();
  if (contacts) check_contact_steps();
}

// Frame k's contacts are read beside frame k's positions (trajectory-format.md: the two are
// sampled at the same steps); a file whose contact steps differ would pair them wrongly.
void H5mdReader::Impl::check_contact_steps() const {
  const std::string C = std::string(h5md::kContacts) + "/step",
                    P = std::string(h5md::kParticles) + "/position/step";
  const auto contact = read_sampling<std::int64_t>(C, H5T_NATIVE_INT64, 0, frames);
  const auto position = read_sampling<std::int64_t>(P, H5T_NATIVE_INT64, 0, frames);
  for (std::size_t k = 0; k < frames; ++k)
    if (contact[k] != position[k])
      fail(C + " of frame " + std::to_string(k) + " is " + std::to_string(contact[k]) + " but " + P + " is " +
           std::to_string(position[k]) + ": contacts must be sampled at the positions' steps");
}

// The frame count is the shortest of all per-frame datasets: a writer killed between flushes may
// have extended some of them and not others.
void H5mdReader::Impl::count_frames() {
  const std::string P = h5md::kParticles, B = h5md::kBox, C = h5md::kContacts;
  std::vector<std::string> series;
  auto add_element = [&](const std::string& p) {
    if (h5::object_type(file.get(), p) != H5O_TYPE_GROUP) return;  // time-independent or absent
    for (const char* part : {"/value", "/step", "/time"})
      if (h5::object_type(file.get(), p + part) == H5O_TYPE_DATASET) series.push_back(p + part);
  };
  for (const char* e : {"position", "velocity", "angular_velocity", "radius", "mass", "species"})
    add_element(P + "/" + e);
  for (const char* e : {"edges", "offset", "tilt"}) add_element(B + "/" + e);
  if (contacts)
    for (const char* e : {"step", "time", "count", "offset"}) series.push_back(C + "/" + e);
  // Our writer marks what its last flush()/close() completed; later rows are not trusted. Read
  // first: a live writer raises it only after the rows it counts are written (SWMR reading).
  std::int64_t complete = 0;
  Hid all = h5::open_group(file.get(), P, path);
  const bool marked =
      h5::read_attr_scalar(all.get(), h5md::kCompleteFrames, H5T_NATIVE_INT64, &complete, path);
  hsize_t shortest = std::numeric_limits<hsize_t>::max();
  for (const auto& s : series) {
    // step/time may be scalars in foreign H5MD files (fixed interval): those do not count frames.
    Hid ds = h5::open_dataset(file.get(), s, path);
    const auto d = h5::dims_of(ds.get(), path, s);
    if (d.empty()) continue;
    shortest = std::min(shortest, d[0]);
  }
  if (marked) shortest = std::min(shortest, hsize_t(std::max<std::int64_t>(complete, 0)));
  frames = std::size_t(shortest);
}

void H5mdReader::Impl::read_box(std::size_t frame, Box& box) const {
  const std::string B = h5md::kBox;
  box.periodic = periodic;
  double edges[3] = {0, 0, 0}, lo[3] = {0, 0, 0}, tilt[3] = {0, 0, 0};
  read_element(B + "/edges", frame, H5T_NATIVE_DOUBLE, 3, sizeof(double), edges);
  if (h5::object_type(file.get(), B + "/offset") != H5O_TYPE_UNKNOWN)
    read_element(B + "/offset", frame, H5T_NATIVE_DOUBLE, 3, sizeof(double), lo);
  if (h5::object_type(file.get(), B + "/tilt") != H5O_TYPE_UNKNOWN)
    read_element(B + "/tilt", frame, H5T_NATIVE_DOUBLE, 3, sizeof(double), tilt);
  box.lo = Vec3(lo[0], lo[1], lo[2]);
  // hi = lo + edges reproduces the written hi exactly only when that sum is exact; we store the
  // edge lengths because H5MD defines them, and document the rounding (docs/trajectory-format.md).
  box.hi = box.lo + Vec3(edges[0], edges[1], edges[2]);
  box.xy = tilt[0];
  box.xz = tilt[1];
  box.yz = tilt[2];
}

Contacts H5mdReader::Impl::read_contacts(std::size_t frame) const {
  const std::string C = h5md::kContacts;
  const std::int64_t count = read_scalar_i64(C + "/count", frame);
  const std::int64_t offset = read_scalar_i64(C + "/offset", frame);
  if (count < 0 || offset < 0)
    fail(C + " frame " + std::to_string(frame) + " has negative count or offset (corrupt)");
  const hsize_t m = hsize_t(count), first = hsize_t(offset);
  Contacts c;
  // Bounds of every column are checked before anything is allocated.
  auto check_len = [&](const std::string& p) {
    const hsize_t len = rows(p);
    if (first > len || m > len - first)
      fail(p + " has " + std::to_string(len) + " rows but frame " + std::to_string(frame) +
           " needs rows " + std::to_string(first) + ".." + std::to_string(first + m) +
           " (corrupt contacts)");
  };
  if (m == 0) return c;
  for (const char* col : {"id_i", "id_j", "force"}) check_len(C + "/" + col);
  c.id_i.resize(m);
  c.id_j.resize(m);
  c.force.resize(m);
  read_column(C + "/id_i", first, m, 1, H5T_NATIVE_INT64, 8, c.id_i.data());
  read_column(C + "/id_j", first, m, 1, H5T_NATIVE_INT64, 8, c.id_j.data());
  read_column(C + "/force", first, m, 3, H5T_NATIVE_DOUBLE, 8, c.force.front().data());
  for (hsize_t k = 0; k < m; ++k)
    if (c.id_i[k] == c.id_j[k])
      fail(C + " frame " + std::to_string(frame) + ": contact " + std::to_string(k) + " joins particle " +
           std::to_string(c.id_i[k]) + " with itself");
  for (const auto& col : h5md::kVec3Columns) {
    const std::string p = C + "/" + col.name;
    if (h5::object_type(file.get(), p) != H5O_TYPE_DATASET) continue;
    check_len(p);
    auto& v = c.*col.member;
    v.resize(m);
    read_column(p, first, m, 3, H5T_NATIVE_DOUBLE, 8, v.front().data());
  }
  for (const auto& col : h5md::kScalarColumns) {
    const std::string p = C + "/" + col.name;
    if (h5::object_type(file.get(), p) != H5O_TYPE_DATASET) continue;
    check_len(p);
    auto& v = c.*col.member;
    v.resize(m);
    read_column(p, first, m, 1, H5T_NATIVE_DOUBLE, 8, v.data());
  }
  return c;
}

H5mdReader::H5mdReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  h5::QuietErrors quiet;
  impl_->path = path;
  impl_->open();
}

H5mdReader::H5mdReader(H5mdReader&&) noexcept = default;
H5mdReader& H5mdReader::operator=(H5mdReader&&) noexcept = default;
H5mdReader::~H5mdReader() {
  if (impl_) {
    h5::QuietErrors quiet;
    impl_->file.reset();
  }
}

std::size_t H5mdReader::frame_count() const { return impl_->frames; }
std::size_t H5mdReader::particle_count() const { return impl_->n; }
bool H5mdReader::has_contacts() const { return impl_->contacts; }
const std::string& H5mdReader::path() const { return impl_->path; }

Contacts H5mdReader::read_contacts(std::size_t frame) const {
  h5::QuietErrors quiet;
  const Impl& r = *impl_;
  r.check_frame(frame);
  return r.contacts ? r.read_contacts(frame) : Contacts{};
}

Snapshot H5mdReader::read_frame(std::size_t frame, bool with_contacts) const {
  h5::QuietErrors quiet;
  const Impl& r = *impl_;
  r.check_frame(frame);
  const std::string P = h5md::kParticles;
  Snapshot s;
  s.source = r.path + " frame " + std::to_string(frame);
  s.step = r.read_scalar_i64(P + "/position/step", frame);
  s.time = r.read_scalar_f64(P + "/position/time", frame);
  r.read_box(frame, s.box);
  auto& p = s.particles;
  p.id = r.ids;
  p.position = r.read_vec3(P + "/position", frame, r.n);
  const H5O_type_t none = H5O_TYPE_UNKNOWN;
  if (h5::object_type(r.file.get(), P + "/velocity") != none)
    p.velocity = r.read_vec3(P + "/velocity", frame, r.n);
  if (h5::object_type(r.file.get(), P + "/angular_velocity") != none)
    p.angular_velocity = r.read_vec3(P + "/angular_velocity", frame, r.n);
  auto read_scalars = [&](const char* name, std::vector<double>& out) {
    if (h5::object_type(r.file.get(), P + "/" + name) == none) return;
    out.resize(r.n);
    r.read_element(P + "/" + name, frame, H5T_NATIVE_DOUBLE, r.n, sizeof(double), out.data());
  };
  read_scalars("radius", p.radius);
  read_scalars("mass", p.mass);
  // as the dump readers: a sphere has a positive radius and mass (nu and P* divide by them)
  for (const auto& [name, values] : {std::pair{"radius", &p.radius}, std::pair{"mass", &p.mass}})
    for (std::size_t k = 0; k < values->size(); ++k)
      if (!(std::isfinite((*values)[k]) && (*values)[k] > 0.0))
        r.fail(P + "/" + name + " frame " + std::to_string(frame) + ": particle " + std::to_string(p.id[k]) + " has " +
               name + " " + fmt::format("{}", (*values)[k]) + ", not a positive number");
  if (h5::object_type(r.file.get(), P + "/species") != none) {
    p.type.resize(r.n);
    r.read_element(P + "/species", frame, H5T_NATIVE_INT, r.n, sizeof(int), p.type.data());
  }
  if (r.contacts && with_contacts) s.contacts = r.read_contacts(frame);
  return s;
}

std::vector<std::int64_t> H5mdReader::steps() const {
  h5::QuietErrors quiet;
  return impl_->read_sampling<std::int64_t>(std::string(h5md::kParticles) + "/position/step",
                                            H5T_NATIVE_INT64, 0, impl_->frames);
}

std::vector<double> H5mdReader::times() const {
  h5::QuietErrors quiet;
  return impl_->read_sampling<double>(std::string(h5md::kParticles) + "/position/time",
                                      H5T_NATIVE_DOUBLE, 0, impl_->frames);
}

std::vector<std::string> H5mdReader::observable_names() const {
  h5::QuietErrors quiet;
  const Impl& r = *impl_;
  if (h5::object_type(r.file.get(), h5md::kObservables) != H5O_TYPE_GROUP) return {};
  Hid g = h5::open_group(r.file.get(), h5md::kObservables, r.path);
  std::vector<std::string> names;
  for (const auto& n : h5::child_names(g.get(), r.path, h5md::kObservables))
    if (h5::object_type(g.get(), n + "/value") == H5O_TYPE_DATASET) names.push_back(n);
  return names;
}

H5mdReader::Series H5mdReader::read_observable(const std::string& name) const {
  h5::QuietErrors quiet;
  const Impl& r = *impl_;
  const std::string g = std::string(h5md::kObservables) + "/" + name;
  if (name.empty() || name.find('/') != std::string::npos ||
      h5::object_type(r.file.get(), g) != H5O_TYPE_GROUP)
    throw std::runtime_error(r.path + ": no observable '" + name + "'");
  const std::string vp = g + "/value";
  Hid ds = h5::open_dataset(r.file.get(), vp, r.path);
  // The mark first (see count_frames).
  Hid group = h5::open_group(r.file.get(), g, r.path);
  std::int64_t complete = 0;
  const bool marked =
      h5::read_attr_scalar(group.get(), h5md::kCompleteRows, H5T_NATIVE_INT64, &complete, r.path);
  const auto d = h5::dims_of(ds.get(), r.path, vp);
  if (d.size() != 1) r.fail(vp + " must be one-dimensional [samples]");
  // A writer killed between flushes may leave step/time shorter than value: keep full rows only.
  hsize_t len = d[0];
  for (const std::string& p : {g + "/step", g + "/time"}) {
    if (h5::object_type(r.file.get(), p) != H5O_TYPE_DATASET) continue;
    Hid sd = h5::open_dataset(r.file.get(), p, r.path);
    const auto sdims = h5::dims_of(sd.get(), r.path, p);
    if (!sdims.empty()) len = std::min(len, sdims[0]);
  }
  if (marked) len = std::min(len, hsize_t(std::max<std::int64_t>(complete, 0)));
  Series out;
  h5::check_read_size(ds.get(), len, sizeof(double), r.path, vp);
  out.value.resize(len);
  h5::read_rows(ds.get(), H5T_NATIVE_DOUBLE, 0, len, out.value.data(), r.path, vp);
  out.step = r.read_sampling<std::int64_t>(g + "/step", H5T_NATIVE_INT64, 0, len);
  out.time = r.read_sampling<double>(g + "/time", H5T_NATIVE_DOUBLE, 0, len);
  return out;
}

bool has_hdf5_signature(const std::string& path) {
  static constexpr char signature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
  char head[8] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(head, sizeof head);
  return in.gcount() == sizeof head && std::equal(head, head + sizeof head, signature);
}

bool is_h5md_file(const std::string& path) {
  h5::QuietErrors quiet;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  if (H5Fis_hdf5(path.c_str()) <= 0) return false;
  const hid_t f = h5::open_for_reading(path);
  // A file locked by a running (non-SWMR) writer cannot be looked into: call it ours, so that
  // format detection hands it to H5mdReader, whose error names the lock.
  if (f < 0) return h5::innermost_error().find("unable to lock file") != std::string::npos;
  Hid file(f, H5Fclose);
  return h5::object_type(f, "/h5md") == H5O_TYPE_GROUP;
}

}  // namespace mm::coarse
