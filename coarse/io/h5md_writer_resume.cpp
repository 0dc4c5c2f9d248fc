// Continuing a trajectory after a restart: the engine resumes from a checkpoint at some step and
// rewrites everything after it, so the file is cut back to that step (and to its last complete
// flush) and the writer's state is rebuilt from what the file holds.
#include "coarse/io/h5md_writer_impl.hpp"

#include <filesystem>
#include <functional>

namespace mm::coarse {

using h5::Hid;
using h5::RowDataset;

namespace {

// Leading rows of a step dataset with step <= after (steps increase along a run).
hsize_t rows_up_to(const RowDataset& step, hsize_t rows, std::int64_t after,
                   const std::string& file, const std::string& path) {
  h5::check_read_size(step.id(), rows, 8, file, path);
  std::vector<std::int64_t> steps(rows);
  step.read(0, rows, steps.data());
  hsize_t keep = 0;
  while (keep < rows && steps[keep] <= after) ++keep;
  return keep;
}

std::int64_t read_mark(hid_t obj, const char* name, hsize_t fallback, const std::string& file) {
  std::int64_t mark = 0;
  if (!h5::read_attr_scalar(obj, name, H5T_NATIVE_INT64, &mark, file)) return std::int64_t(fallback);
  return std::max<std::int64_t>(mark, 0);
}

}  // namespace

H5mdWriter H5mdWriter::resume(const std::string& path, std::int64_t step,
                              const H5mdWriterOptions& options) {
  h5::QuietErrors quiet;
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->opt = options;
  impl->reopen(step);
  return H5mdWriter(std::move(impl));
}

void H5mdWriter::Impl::reopen(std::int64_t after) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw std::runtime_error(path + ": no such file (nothing to resume)");
  if (H5Fis_hdf5(path.c_str()) <= 0) throw std::runtime_error(path + ": not a readable HDF5 file");
  // A killed writer's file is continued; a live writer's file is not touched.
  lock = h5::WriterLock::acquire(path);
  const Hid fapl = h5::crash_safe_file_access(path, true);  // as when created, flags cleared
  file = Hid(h5::check(H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl.get()), path,
                       "cannot open to resume (truncated, corrupt, or open elsewhere?)"),
             H5Fclose);
  const hid_t f = file.get();
  // A writer killed inside a flush may have written beyond the end-of-allocation its superblock
  // records; allocating from there on would overwrite what the file's index may already point
  // to. `h5clear --increment=0` does the same.
  if (H5Fincrement_filesize(f, 0) < 0) h5::fail(path, "cannot set the end of allocation");
  // SWMR writing from the start: the cut-back below is then as crash-safe as any flush. A file of
  // the older format (superblock 2, before SWMR writing) goes on without it.
  swmr = H5Fstart_swmr_write(f) >= 0;
  H5Eclear2(H5E_DEFAULT);
  if (h5::object_type(f, "/h5md") != H5O_TYPE_GROUP)
    throw std::runtime_error(path + ": not an H5MD file (no /h5md group)");
  const std::string P = h5md::kParticles, B = h5md::kBox, C = h5md::kContacts;
  std::vector<std::function<void()>> cut;  // the datasets' cut-back, done after the marks
  std::map<std::string, hsize_t> kept_rows;  // per observable

  if (h5::object_type(f, P) == H5O_TYPE_GROUP) {
    particles_all = h5::open_group(f, P, path);
    const hid_t all = particles_all.get();
    position.open(all, "position", H5T_NATIVE_DOUBLE, path, P + "/position");
    has_velocity = h5::object_type(all, "velocity") == H5O_TYPE_GROUP;
    has_angular_velocity = h5::object_type(all, "angular_velocity") == H5O_TYPE_GROUP;
    if (has_velocity) velocity.open(all, "velocity", H5T_NATIVE_DOUBLE, path, P + "/velocity");
    if (has_angular_velocity)
      angular_velocity.open(all, "angular_velocity", H5T_NATIVE_DOUBLE, path,
                            P + "/angular_velocity");
    Hid box = h5::open_group(f, B, path);
    box_edges.open(box.get(), "edges", H5T_NATIVE_DOUBLE, path, B + "/edges");
    box_offset.open(box.get(), "offset", H5T_NATIVE_DOUBLE, path, B + "/offset");
    box_tilt.open(box.get(), "tilt", H5T_NATIVE_DOUBLE, path, B + "/tilt");
    has_contacts = h5::object_type(f, C) == H5O_TYPE_GROUP;
    if (has_contacts) {
      contacts_group = h5::open_group(f, C, path);
      const hid_t g = contacts_group.get();
      c_step = RowDataset::open(g, "step", H5T_NATIVE_INT64, path, C + "/step");
      c_time = RowDataset::open(g, "time", H5T_NATIVE_DOUBLE, path, C + "/time");
      c_count = RowDataset::open(g, "count", H5T_NATIVE_INT64, path, C + "/count");
      c_offset = RowDataset::open(g, "offset", H5T_NATIVE_INT64, path, C + "/offset");
      c_id_i = RowDataset::open(g, "id_i", H5T_NATIVE_INT64, path, C + "/id_i");
      c_id_j = RowDataset::open(g, "id_j", H5T_NATIVE_INT64, path, C + "/id_j");
      c_force = RowDataset::open(g, "force", H5T_NATIVE_DOUBLE, path, C + "/force");
      for (const auto& col : h5md::kVec3Columns)
        if (h5::object_type(g, col.name) == H5O_TYPE_DATASET)
          c_optional[col.name] =
              RowDataset::open(g, col.name, H5T_NATIVE_DOUBLE, path, C + "/" + col.name);
      for (const auto& col : h5md::kScalarColumns)
        if (h5::object_type(g, col.name) == H5O_TYPE_DATASET)
          c_optional[col.name] =
              RowDataset::open(g, col.name, H5T_NATIVE_DOUBLE, path, C + "/" + col.name);
    }

    // Frames complete in every dataset and in the last flush, then those up to the step.
    hsize_t complete = std::min({position.rows(), box_edges.rows(), box_offset.rows(),
                                 box_tilt.rows()});
    if (has_velocity) complete = std::min(complete, velocity.rows());
    if (has_angular_velocity) complete = std::min(complete, angular_velocity.rows());
    if (has_contacts)
      complete = std::min({complete, c_step.rows(), c_time.rows(), c_count.rows(), c_offset.rows()});
    complete = std::min(complete, hsize_t(read_mark(all, h5md::kCompleteFrames, complete, path)));
    const hsize_t keep = rows_up_to(position.step, complete, after, path, P + "/position/step");
    cut.push_back([this, keep] {
      for (h5md::TimeSeries* ts : {&position, &velocity, &angular_velocity, &box_edges,
                                   &box_offset, &box_tilt})
        if (ts->value.valid()) ts->truncate(keep);
    });
    frames = std::size_t(keep);

    // The fixed particle set, for validating the frames still to come.
    const std::size_t n = std::size_t(position.value.row_dims().at(0));
    ids.resize(n);
    radius.resize(n);
    mass.resize(n);
    auto read_fixed = [&](const char* name, hid_t mtype, void* buf) {
      Hid ds = h5::open_dataset(all, name, path);
      const auto d = h5::dims_of(ds.get(), path, P + "/" + name);
      if (d.size() != 1 || d[0] != n) h5::fail(path, P + "/" + name + " does not match positions");
      h5::read_rows(ds.get(), mtype, 0, n, buf, path, P + "/" + name);
    };
    read_fixed("id", H5T_NATIVE_INT64, ids.data());
    id_set.insert(ids.begin(), ids.end());
    read_fixed("radius", H5T_NATIVE_DOUBLE, radius.data());
    read_fixed("mass", H5T_NATIVE_DOUBLE, mass.data());
    if (h5::object_type(all, "species") == H5O_TYPE_DATASET) {
      types.resize(n);
      read_fixed("species", H5T_NATIVE_INT, types.data());
    }

    if (has_contacts) {
      // Contacts of the kept frames end where the last kept frame's rows end.
      contacts_total = 0;
      if (keep > 0) {
        std::int64_t offset = 0, count = 0;
        c_offset.read(keep - 1, 1, &offset);
        c_count.read(keep - 1, 1, &count);
        contacts_total = offset + count;
      }
      std::vector<RowDataset*> columns{&c_id_i, &c_id_j, &c_force};
      for (auto& [name, col] : c_optional) columns.push_back(&col);
      for (RowDataset* col : columns)
        if (contacts_total < 0 || hsize_t(contacts_total) > col->rows())
          h5::fail(path, C + " offsets exceed its columns (corrupt contacts)");
      cut.push_back([this, columns, keep] {
        for (RowDataset* col : columns) col->truncate(hsize_t(contacts_total));
        for (RowDataset* ds : {&c_step, &c_time, &c_count, &c_offset}) ds->truncate(keep);
      });
      contact_columns_fixed = contacts_total > 0 || !c_optional.empty();
    }
  }

  if (h5::object_type(f, h5md::kObservables) == H5O_TYPE_GROUP) {
    const std::string O = h5md::kObservables;
    observables_group = h5::open_group(f, O, path);
    for (const auto& name : h5::child_names(observables_group.get(), path, O)) {
      if (h5::object_type(observables_group.get(), name + "/value") != H5O_TYPE_DATASET) continue;
      h5md::TimeSeries& ts = observables[name];
      ts.open(observables_group.get(), name, H5T_NATIVE_DOUBLE, path, O + "/" + name);
      hsize_t complete = ts.rows();
      complete = std::min(complete, hsize_t(read_mark(ts.group.get(), h5md::kCompleteRows,
                                                      complete, path)));
      const hsize_t rows = rows_up_to(ts.step, complete, after, path, O + "/" + name + "/step");
      kept_rows[name] = rows;
      cut.push_back([&ts, rows] { ts.truncate(rows); });
    }
  }
  // The cut-back file is the new flushed state. The marks come down first, on their own, and
  // only then the datasets: a kill at any moment leaves marks that count only kept rows.
  if (particles_all.valid())
    h5::set_attr_i64(particles_all.get(), h5md::kCompleteFrames, std::int64_t(frames), path);
  for (auto& [name, series] : observables)
    h5::set_attr_i64(series.group.get(), h5md::kCompleteRows, std::int64_t(kept_rows[name]), path);
  if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) h5::fail(path, "cannot flush");
  for (const auto& c : cut) c();
  if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) h5::fail(path, "cannot flush");
}

}  // namespace mm::coarse
