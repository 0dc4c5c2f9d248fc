#include "coarse/io/h5md_writer.hpp"

#include "coarse/io/h5md_writer_impl.hpp"

#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

namespace mm::coarse {

using h5::Hid;
using h5::RowDataset;

namespace {
const double* flat(const std::vector<Vec3>& v) { return v.empty() ? nullptr : v.front().data(); }
}  // namespace

H5mdWriter::H5mdWriter(const std::string& path, const H5mdWriterOptions& options)
    : impl_(std::make_unique<Impl>()) {
  h5::QuietErrors quiet;
  Impl& w = *impl_;
  w.path = path;
  w.opt = options;
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec);
  if (!options.overwrite && exists)
    throw std::runtime_error(path + ": file exists; refusing to overwrite it (set overwrite)");
  // A live writer's file is not truncated under it (its SWMR mode does not keep HDF5's lock).
  if (exists) w.lock = h5::WriterLock::acquire(path);
  // Crash safety: HDF5 may write metadata or chunks between flushes. With the free-space strategy
  // NONE every allocation goes to the end of the file, so such writes never overwrite space that
  // the last flushed state still uses (the default strategy reuses freed space). Flushes are made
  // atomic by SWMR writing, started at the end of this constructor (flush_file says how).
  Hid fcpl(h5::check(H5Pcreate(H5P_FILE_CREATE), path, "cannot make file properties"), H5Pclose);
  h5::check(H5Pset_file_space_strategy(fcpl.get(), H5F_FSPACE_STRATEGY_NONE, 0, 1), path,
            "cannot set file space strategy");
  // Room in the root group's header for its four links (h5md, particles, contacts, observables).
  h5::check(H5Pset_est_link_info(fcpl.get(), 6, 16), path, "cannot set root group properties");
  // Metadata written between flushes (cache evictions) could point past the end-of-file address
  // of the last flushed superblock: a killed writer then leaves an unreadable file. No evictions.
  const Hid fapl = h5::crash_safe_file_access(path);
  w.file = Hid(h5::check(H5Fcreate(path.c_str(), options.overwrite ? H5F_ACC_TRUNC : H5F_ACC_EXCL,
                                   fcpl.get(), fapl.get()),
                         path, "cannot create HDF5 file"),
               H5Fclose);
  if (!exists) w.lock = h5::WriterLock::acquire(path);
  Hid h5md = h5::create_group(w.file.get(), "h5md", path, 2);
  h5::write_attr_ints(h5md.get(), "version", {1, 1}, path);
  Hid author = h5::create_group(h5md.get(), "author", path);
  h5::write_attr_string(author.get(), "name", options.author, path);
  Hid creator = h5::create_group(h5md.get(), "creator", path);
  h5::write_attr_string(creator.get(), "name", options.creator, path);
  h5::write_attr_string(creator.get(), "version", options.creator_version, path);
  // SWMR writing from here on (flush_file says why); this writes the file as it is so far.
  author.reset();
  creator.reset();
  h5md.reset();
  if (H5Fstart_swmr_write(w.file.get()) < 0) h5::fail(path, "cannot start SWMR writing");
  w.swmr = true;
}

H5mdWriter::H5mdWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
H5mdWriter::H5mdWriter(H5mdWriter&&) noexcept = default;
H5mdWriter& H5mdWriter::operator=(H5mdWriter&&) noexcept = default;

H5mdWriter::~H5mdWriter() {
  if (!impl_) return;
  try {
    close();
  } catch (...) {
    // A destructor cannot report; close() explicitly to see errors.
  }
}

void H5mdWriter::Impl::validate(const Snapshot& s) const {
  const auto& p = s.particles;
  const std::size_t n = p.size();
  if (n == 0) frame_error(s, "snapshot has no particles");
  if (p.id.size() != n) frame_error(s, "id has " + std::to_string(p.id.size()) + " entries for " +
                                           std::to_string(n) + " positions");
  if (p.radius.size() != n) frame_error(s, "radius has " + std::to_string(p.radius.size()) +
                                               " entries for " + std::to_string(n) + " positions");
  if (p.mass.size() != n) frame_error(s, "mass has " + std::to_string(p.mass.size()) +
                                             " entries for " + std::to_string(n) + " positions");
  if (!p.velocity.empty() && p.velocity.size() != n) frame_error(s, "velocity size differs from position size");
  if (!p.angular_velocity.empty() && p.angular_velocity.size() != n)
    frame_error(s, "angular_velocity size differs from position size");
  if (!p.type.empty() && p.type.size() != n) frame_error(s, "type size differs from position size");
  if (has_layout()) {
    if (n != ids.size())
      frame_error(s, "particle count changed from " + std::to_string(ids.size()) + " to " +
                         std::to_string(n) + " (the schema stores a fixed particle set)");
    if (p.id != ids) frame_error(s, "particle ids or their order changed since the first frame");
    if (p.radius != radius) frame_error(s, "radius changed since the first frame (stored once)");
    if (p.mass != mass) frame_error(s, "mass changed since the first frame (stored once)");
    if (!types.empty() && p.type != types)
      frame_error(s, "type changed since the first frame (stored once as species)");
    if (has_velocity && !p.has_velocity()) frame_error(s, "velocity missing (the first frame had it)");
    if (has_angular_velocity && !p.has_angular_velocity())
      frame_error(s, "angular_velocity missing (the first frame had it)");
    if (!has_contacts && s.contacts && s.contacts->size() > 0 && opt.write_contacts)
      frame_error(s, "has contacts but the first frame had no contact list (give the first frame "
                     "an empty Contacts to record contacts)");
  }
  if (s.contacts && (has_contacts || !has_layout()) && opt.write_contacts) {
    const Contacts& c = *s.contacts;
    const std::size_t m = c.size();
    if (c.id_j.size() != m || c.force.size() != m)
      frame_error(s, "contacts: id_i, id_j and force must have the same length");
    auto check_col = [&](const char* name, std::size_t size) {
      if (size != 0 && size != m)
        frame_error(s, std::string("contacts: ") + name + " has " + std::to_string(size) +
                           " entries for " + std::to_string(m) + " contacts");
      if (m == 0 || !contact_columns_fixed) return;
      const bool stored = c_optional.count(name) > 0;
      if (stored && size == 0)
        frame_error(s, std::string("contacts: column ") + name +
                           " missing (recorded since the first frame with contacts)");
      if (!stored && size != 0)
        frame_error(s, std::string("contacts: column ") + name +
                           " was absent in the first frame with contacts and cannot be added");
    };
    for (const auto& col : h5md::kVec3Columns) check_col(col.name, (c.*col.member).size());
    for (const auto& col : h5md::kScalarColumns) check_col(col.name, (c.*col.member).size());
    // Every contact joins two distinct particles of the file (e.g. no wall contacts with id 0).
    std::unordered_set<std::int64_t> first_ids;
    if (!has_layout()) first_ids.insert(p.id.begin(), p.id.end());
    const auto& known = has_layout() ? id_set : first_ids;
    for (std::size_t k = 0; k < m; ++k) {
      if (!known.count(c.id_i[k]) || !known.count(c.id_j[k]) || c.id_i[k] == c.id_j[k])
        frame_error(s, "contact " + std::to_string(k) + " joins ids " + std::to_string(c.id_i[k]) +
                           " and " + std::to_string(c.id_j[k]) +
                           ", not two distinct particles of the file");
    }
  }
  if (!has_layout() && std::unordered_set<std::int64_t>(p.id.begin(), p.id.end()).size() != n)
    frame_error(s, "particle ids are not unique");
}

void H5mdWriter::Impl::create_layout(const Snapshot& s) {
  const auto& p = s.particles;
  const hsize_t n = p.size();
  const int gz = opt.gzip_level;
  const hid_t f = file.get();
  Hid particles = h5::create_group(f, "particles", path, 1);
  particles_all = h5::create_group(particles.get(), "all", path, 8);
  const Hid& all = particles_all;
  const std::string P = h5md::kParticles;
  // The mark exists from the start, at 0: in SWMR mode a flush then only rewrites its value.
  h5::set_attr_i64(all.get(), h5md::kCompleteFrames, 0, path);
  created.insert(created.end(), {"/particles", P});

  Hid box = h5::create_group(all.get(), "box", path, 3);
  h5::write_attr_int(box.get(), "dimension", 3, path);
  std::vector<std::string> boundary;
  for (bool per : s.box.periodic) boundary.push_back(per ? "periodic" : "none");
  h5::write_attr_strings(box.get(), "boundary", boundary, path);
  const std::string B = h5md::kBox;
  created.push_back(B);
  for (const char* e : {"edges", "offset", "tilt"})
    for (const char* part : {"", "/value", "/step", "/time"})
      created.push_back(B + "/" + e + part);
  box_edges.create(box.get(), "edges", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3},
                   h5md::kSeriesChunkBytes * 3, 0, path, B + "/edges");
  box_offset.create(box.get(), "offset", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3},
                    h5md::kSeriesChunkBytes * 3, 0, path, B + "/offset");
  box_tilt.create(box.get(), "tilt", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3},
                  h5md::kSeriesChunkBytes * 3, 0, path, B + "/tilt");

  position.create(all.get(), "position", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n, 3},
                  h5md::kArrayChunkBytes, gz, path, P + "/position");
  has_velocity = opt.write_velocity && p.has_velocity();
  if (has_velocity)
    velocity.create(all.get(), "velocity", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n, 3},
                    h5md::kArrayChunkBytes, gz, path, P + "/velocity");
  has_angular_velocity = opt.write_angular_velocity && p.has_angular_velocity();
  if (has_angular_velocity)
    angular_velocity.create(all.get(), "angular_velocity", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                            {n, 3}, h5md::kArrayChunkBytes, gz, path, P + "/angular_velocity");

  for (const char* e : {"position", "velocity", "angular_velocity"})
    if (h5::object_type(all.get(), e) == H5O_TYPE_GROUP)
      for (const char* part : {"", "/value", "/step", "/time"})
        created.push_back(P + "/" + e + part);

  // Time-independent H5MD elements: plain datasets.
  h5::write_fixed(all.get(), "id", H5T_STD_I64LE, H5T_NATIVE_INT64, {n}, p.id.data(), path);
  h5::write_fixed(all.get(), "radius", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n}, p.radius.data(), path);
  h5::write_fixed(all.get(), "mass", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n}, p.mass.data(), path);
  if (!p.type.empty())
    h5::write_fixed(all.get(), "species", H5T_STD_I32LE, H5T_NATIVE_INT, {n}, p.type.data(), path);
  for (const char* e : {"id", "radius", "mass", "species"})
    if (h5::object_type(all.get(), e) == H5O_TYPE_DATASET) created.push_back(P + "/" + e);
  ids = p.id;
  id_set.insert(ids.begin(), ids.end());
  radius = p.radius;
  mass = p.mass;
  types = p.type;

  has_contacts = opt.write_contacts && s.contacts.has_value();
  if (has_contacts) {
    Hid contacts = h5::create_group(f, "contacts", path, 1);
    // 7 links now, up to 6 optional columns later (room reserved for all of them).
    contacts_group = h5::create_group(contacts.get(), "all", path, 13);
    const hid_t g = contacts_group.get();
    const std::string C = h5md::kContacts;
    created.insert(created.end(), {"/contacts", C});
    for (const char* name : {"step", "time", "count", "offset", "id_i", "id_j", "force"})
      created.push_back(C + "/" + name);
    auto series = [&](const char* name, hid_t ft, hid_t mt) {
      return RowDataset::create(g, name, ft, mt, {}, h5md::kSeriesChunkBytes, 0, path,
                                C + "/" + name);
    };
    c_step = series("step", H5T_STD_I64LE, H5T_NATIVE_INT64);
    c_time = series("time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
    c_count = series("count", H5T_STD_I64LE, H5T_NATIVE_INT64);
    c_offset = series("offset", H5T_STD_I64LE, H5T_NATIVE_INT64);
    auto column = [&](const char* name, hid_t ft, hid_t mt, std::vector<hsize_t> row) {
      return RowDataset::create(g, name, ft, mt, std::move(row), h5md::kArrayChunkBytes, gz, path,
                                C + "/" + name);
    };
    c_id_i = column("id_i", H5T_STD_I64LE, H5T_NATIVE_INT64, {});
    c_id_j = column("id_j", H5T_STD_I64LE, H5T_NATIVE_INT64, {});
    c_force = column("force", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3});
  }
}

// The optional columns are those present in the first frame that has at least one contact.
void H5mdWriter::Impl::fix_contact_columns(const Contacts& c) {
  const hid_t g = contacts_group.get();
  const std::string C = h5md::kContacts;
  for (const auto& col : h5md::kVec3Columns)
    if (!(c.*col.member).empty()) {
      c_optional[col.name] =
          RowDataset::create(g, col.name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3},
                             h5md::kArrayChunkBytes, opt.gzip_level, path, C + "/" + col.name);
      created.push_back(C + "/" + col.name);
    }
  for (const auto& col : h5md::kScalarColumns)
    if (!(c.*col.member).empty()) {
      c_optional[col.name] =
          RowDataset::create(g, col.name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {},
                             h5md::kArrayChunkBytes, opt.gzip_level, path, C + "/" + col.name);
      created.push_back(C + "/" + col.name);
    }
  contact_columns_fixed = true;
}

void H5mdWriter::Impl::write_contacts(const Snapshot& s) {
  const Contacts empty;
  const Contacts& c = s.contacts ? *s.contacts : empty;
  const hsize_t m = c.size();
  if (m > 0) {
    if (!contact_columns_fixed) fix_contact_columns(c);
    // Flat columns first, per-frame count/offset last: a reader never sees an offset + count
    // beyond the columns' length.
    c_id_i.append(c.id_i.data(), m);
    c_id_j.append(c.id_j.data(), m);
    c_force.append(flat(c.force), m);
    for (const auto& col : h5md::kVec3Columns)
      if (auto it = c_optional.find(col.name); it != c_optional.end())
        it->second.append(flat(c.*col.member), m);
    for (const auto& col : h5md::kScalarColumns)
      if (auto it = c_optional.find(col.name); it != c_optional.end())
        it->second.append((c.*col.member).data(), m);
  }
  const std::int64_t count = std::int64_t(m), offset = contacts_total;
  c_offset.append(&offset, 1);
  c_count.append(&count, 1);
  c_step.append(&s.step, 1);
  c_time.append(&s.time, 1);
  contacts_total += count;
}

void H5mdWriter::Impl::write_particles(const Snapshot& s) {
  const auto& p = s.particles;
  position.append(s.step, s.time, flat(p.position));
  if (has_velocity) velocity.append(s.step, s.time, flat(p.velocity));
  if (has_angular_velocity) angular_velocity.append(s.step, s.time, flat(p.angular_velocity));
  const Vec3 edges = s.box.lengths();
  const double tilt[3] = {s.box.xy, s.box.xz, s.box.yz};
  box_edges.append(s.step, s.time, edges.data());
  box_offset.append(s.step, s.time, s.box.lo.data());
  box_tilt.append(s.step, s.time, tilt);
}

void H5mdWriter::append(const Snapshot& s) {
  if (!impl_ || !impl_->file.valid()) throw std::runtime_error("H5mdWriter: append after close");
  h5::QuietErrors quiet;
  Impl& w = *impl_;
  w.validate(s);
  if (!w.has_layout()) w.create_layout(s);
  if (w.has_contacts) w.write_contacts(s);
  w.write_particles(s);
  ++w.frames;
}

void H5mdWriter::append_observables(std::int64_t step, double time,
                                    const std::vector<std::pair<std::string, double>>& values) {
  if (!impl_ || !impl_->file.valid())
    throw std::runtime_error("H5mdWriter: append_observables after close");
  h5::QuietErrors quiet;
  Impl& w = *impl_;
  std::set<std::string> names;
  for (const auto& [name, v] : values) {
    (void)v;
    if (name.empty() || name == "." || name.find('/') != std::string::npos)
      throw std::runtime_error(w.path + ": invalid observable name '" + name + "'");
    if (!names.insert(name).second)
      throw std::runtime_error(w.path + ": observable '" + name + "' given twice");
  }
  if (w.observables.empty()) {
    if (values.empty()) throw std::runtime_error(w.path + ": append_observables with no values");
    const std::string O = h5md::kObservables;
    if (!h5::path_exists(w.file.get(), "observables")) {
      w.observables_group =
          h5::create_group(w.file.get(), "observables", w.path, unsigned(values.size()));
      w.created.push_back(O);
    }
    for (const auto& [name, v] : values) {
      (void)v;
      h5md::TimeSeries& ts = w.observables[name];
      ts.create(w.observables_group.get(), name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {},
                h5md::kSeriesChunkBytes, 0, w.path, O + "/" + name);
      h5::set_attr_i64(ts.group.get(), h5md::kCompleteRows, 0, w.path);
      for (const char* part : {"", "/value", "/step", "/time"}) w.created.push_back(O + "/" + name + part);
    }
  } else {
    bool same = names.size() == w.observables.size();
    for (const auto& n : names) same = same && w.observables.count(n) > 0;
    if (!same) {
      std::string expected;
      for (const auto& [n, ts] : w.observables) expected += (expected.empty() ? "" : ", ") + n;
      throw std::runtime_error(w.path + ": observables at step " + std::to_string(step) +
                               " differ from the first call's set {" + expected + "}");
    }
  }
  for (const auto& [name, v] : values) w.observables.at(name).append(step, time, &v);
}

// The marks change only here, right before HDF5 writes everything out: between flushes they keep
// the value of the last flush in memory and on disk alike.
void H5mdWriter::Impl::mark_complete() {
  if (particles_all.valid())
    h5::set_attr_i64(particles_all.get(), h5md::kCompleteFrames, std::int64_t(frames), path);
  for (auto& [name, series] : observables)
    h5::set_attr_i64(series.group.get(), h5md::kCompleteRows, std::int64_t(series.value.rows()),
                     path);
}

// A flush after which a kill at any moment, inside the next flush too, leaves a file that reads
// at least what this one wrote (docs/trajectory-format.md, "Crash safety"):
//  1. In SWMR mode (started when the file was created) HDF5 orders its metadata writes by flush
//     dependencies, so that the file never points to an address not yet written: a file killed
//     during the flush holds a consistent mix of the old and the new state. Objects created
//     since the last flush are written first, each on its own and children before parents
//     (H5Oflush), so the links naming them never reach the disk before they do.
//  2. The marks (complete_frames, complete_rows) are raised only once (1) has returned, by a
//     second flush that rewrites nothing but them: on disk a mark never counts a row whose data
//     and index are not written.
void H5mdWriter::Impl::flush_file(bool closing) {
  const hid_t f = file.get();
  if (swmr) {
    for (auto it = created.rbegin(); it != created.rend(); ++it) {
      Hid obj(h5::check(H5Oopen(f, it->c_str(), H5P_DEFAULT), path, "cannot open " + *it), H5Oclose);
      if (H5Oflush(obj.get()) < 0) h5::fail(path, "cannot flush " + *it);
    }
  }
  created.clear();
  if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) h5::fail(path, "cannot flush");
  mark_complete();
  if (!closing && H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) h5::fail(path, "cannot flush the marks");
}

void H5mdWriter::flush() {
  if (!impl_ || !impl_->file.valid()) throw std::runtime_error("H5mdWriter: flush after close");
  h5::QuietErrors quiet;
  impl_->flush_file(false);
}

void H5mdWriter::close() {
  if (!impl_ || !impl_->file.valid()) return;
  h5::QuietErrors quiet;
  Impl& w = *impl_;
  w.flush_file(true);  // the marks reach the disk with H5Fclose, after everything else
  // Children first; the file id last, so HDF5 really closes (and completes) the file.
  w.position = {};
  w.velocity = {};
  w.angular_velocity = {};
  w.box_edges = {};
  w.box_offset = {};
  w.box_tilt = {};
  w.c_step = {}; w.c_time = {}; w.c_count = {}; w.c_offset = {};
  w.c_id_i = {}; w.c_id_j = {}; w.c_force = {};
  w.c_optional.clear();
  w.contacts_group.reset();
  w.particles_all.reset();
  w.observables.clear();
  w.observables_group.reset();
  if (!w.file.close()) h5::fail(w.path, "cannot close");
  w.lock.release();
}

std::size_t H5mdWriter::frames_written() const { return impl_ ? impl_->frames : 0; }
const std::string& H5mdWriter::path() const { return impl_->path; }

}  // namespace mm::coarse
