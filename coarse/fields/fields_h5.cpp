#include "coarse/fields/fields_h5.hpp"

#include <hdf5.h>

#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <memory>
#include <type_traits>
#include <stdexcept>

namespace mm::coarse {

namespace {

// RAII for one HDF5 identifier.
class H5Id {
 public:
  H5Id(hid_t id, herr_t (*close)(hid_t), const std::string& what) : id_(id), close_(close) {
    if (id < 0) throw std::runtime_error(what);
  }
  ~H5Id() {
    if (id_ >= 0) close_(id_);
  }
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  operator hid_t() const { return id_; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

class Writer {
 public:
  Writer(const std::string& path, const std::string& shown) : shown_(shown),
      file_(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
            fmt::format("{}: cannot create the HDF5 file", shown)) {}
  hid_t file() const { return file_; }

  hid_t group(const char* name) {
    groups_.emplace_back(std::make_unique<H5Id>(H5Gcreate2(file_, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                                                H5Gclose, fmt::format("{}: cannot create group {}", shown_, name)));
    return *groups_.back();
  }

  void dataset(hid_t where, const std::string& name, const std::vector<hsize_t>& dims, const double* data,
               const std::string& unit = "") {
    const std::string what = fmt::format("{}: dataset {}", shown_, name);
    H5Id space(H5Screate_simple(int(dims.size()), dims.data(), nullptr), H5Sclose, what + ": dataspace");
    H5Id set(H5Dcreate2(where, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
             H5Dclose, what + ": cannot create");
    if (H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
      throw std::runtime_error(what + ": write failed");
    if (!unit.empty()) string_attribute(set, "unit", unit, what);
  }

  void string_attribute(hid_t where, const char* name, const std::string& value, const std::string& what = "") {
    const std::string w = fmt::format("{}: attribute {}", what.empty() ? shown_ : what, name);
    H5Id type(H5Tcopy(H5T_C_S1), H5Tclose, w);
    H5Tset_size(type, std::max<std::size_t>(1, value.size()));
    H5Tset_strpad(type, H5T_STR_NULLTERM);
    H5Id space(H5Screate(H5S_SCALAR), H5Sclose, w);
    H5Id attr(H5Acreate2(where, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, w + ": cannot create");
    if (H5Awrite(attr, type, value.c_str()) < 0) throw std::runtime_error(w + ": write failed");
  }

  template <class T>
  void array_attribute(hid_t where, const char* name, const std::vector<T>& values) {
    const std::string w = fmt::format("{}: attribute {}", shown_, name);
    const hsize_t n = values.size();
    H5Id space(n ? H5Screate_simple(1, &n, nullptr) : H5Screate(H5S_NULL), H5Sclose, w);
    const hid_t file_type = std::is_integral_v<T> ? H5T_STD_I64LE : H5T_IEEE_F64LE;
    const hid_t mem_type = std::is_integral_v<T> ? H5T_NATIVE_LLONG : H5T_NATIVE_DOUBLE;
    H5Id attr(H5Acreate2(where, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, w + ": cannot create");
    if (n && H5Awrite(attr, mem_type, values.data()) < 0) throw std::runtime_error(w + ": write failed");
  }

 private:
  std::string shown_;
  H5Id file_;
  std::vector<std::unique_ptr<H5Id>> groups_;
};

const char* sign_convention =
    "compressive positive: sigma_c = sum_c f_c (x) l_c psi_c, f_c the force on i by j, l_c = x_i - x_j "
    "(minimum image); sigma_k = K - j (x) j / rho; tensors row-major, component 3a+b = (a,b)";

std::string xdmf_text(const std::string& h5_name, const CgFields& f, const FieldsMetadata& meta) {
  const GridSpec& g = f.grid;
  const std::string dims = fmt::format("{} {} {}", g.n[2], g.n[1], g.n[0]);
  std::string out = "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n";
  out += "  <Grid Name=\"fields\" GridType=\"Uniform\">\n";
  out += fmt::format("   <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"{}\"/>\n", dims);
  out += "   <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n";
  out += fmt::format("    <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">{:.17g} {:.17g} {:.17g}</DataItem>\n",
                     g.node(2, 0), g.node(1, 0), g.node(0, 0));
  out += fmt::format("    <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">{:.17g} {:.17g} {:.17g}</DataItem>\n",
                     g.spacing(2), g.spacing(1), g.spacing(0));
  out += "   </Geometry>\n";
  if (!meta.times.empty()) out += fmt::format("   <Time Value=\"{:.17g}\"/>\n", meta.times.back());
  for (const Field& field : f.fields) {
    const char* type = field.components == 1 ? "Scalar" : field.components == 3 ? "Vector" : "Tensor";
    const std::string d = field.components == 1 ? dims : fmt::format("{} {}", dims, field.components);
    out += fmt::format("   <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"Node\">\n", field.name, type);
    out += fmt::format("    <DataItem Dimensions=\"{}\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{}:/fields/{}</DataItem>\n",
                       d, h5_name, field.name);
    out += "   </Attribute>\n";
  }
  out += "  </Grid>\n </Domain>\n</Xdmf>\n";
  return out;
}

}  // namespace

std::string fields_xdmf_path(const std::string& path) {
  return std::filesystem::path(path).replace_extension(".xdmf").string();
}

std::string write_fields_h5(const std::string& path, const CgFields& f, const FieldsMetadata& meta) {
  if (fields_xdmf_path(path) == path)
    throw std::invalid_argument(fmt::format("{}: the fields' HDF5 file would be overwritten by the .xdmf "
                                            "written beside it: give the fields file another extension "
                                            "(fields.h5)", path));
  const std::string tmp = path + ".tmp";
  {
    Writer w(tmp, path);
    const GridSpec& g = f.grid;
    const hid_t root = w.file();
    w.string_attribute(root, "kernel", meta.kernel);
    w.array_attribute(root, "width", std::vector<double>{meta.width});
    w.array_attribute(root, "cutoff", std::vector<double>{meta.cutoff});
    w.string_attribute(root, "width_convention", "per-axis standard deviation of the kernel");
    w.string_attribute(root, "method", meta.method);
    w.string_attribute(root, "source", meta.source);
    w.string_attribute(root, "rattlers", meta.rattlers);
    w.array_attribute(root, "frames_averaged", std::vector<long long>{f.frames});
    w.array_attribute(root, "times", meta.times);
    w.array_attribute(root, "steps", meta.steps);
    w.string_attribute(root, "sign_convention", sign_convention);
    const hid_t grid = w.group("grid");
    w.array_attribute(grid, "n", std::vector<long long>{g.n[0], g.n[1], g.n[2]});
    w.array_attribute(grid, "lo", std::vector<double>{g.lo[0], g.lo[1], g.lo[2]});
    w.array_attribute(grid, "length", std::vector<double>{g.length[0], g.length[1], g.length[2]});
    w.array_attribute(grid, "spacing", std::vector<double>{g.spacing(0), g.spacing(1), g.spacing(2)});
    for (int a = 0; a < 3; ++a) {
      std::vector<double> x(g.n[a]);
      for (int i = 0; i < g.n[a]; ++i) x[i] = g.node(a, i);
      w.dataset(grid, std::string(1, "xyz"[a]), {hsize_t(g.n[a])}, x.data(), "length");
    }
    const hid_t fields = w.group("fields");
    for (const Field& field : f.fields) {
      std::vector<hsize_t> dims{hsize_t(g.n[2]), hsize_t(g.n[1]), hsize_t(g.n[0])};
      if (field.components > 1) dims.push_back(hsize_t(field.components));
      w.dataset(fields, field.name, dims, field.values.data(), field.unit);
    }
    if (H5Fflush(w.file(), H5F_SCOPE_GLOBAL) < 0) throw std::runtime_error(path + ": flush failed");
  }
  std::filesystem::rename(tmp, path);
  const std::filesystem::path p(path);
  const std::string xdmf = fields_xdmf_path(path);
  std::ofstream out(xdmf);
  out << xdmf_text(p.filename().string(), f, meta);
  if (!out) throw std::runtime_error(xdmf + ": write failed");
  return xdmf;
}

void write_fields_csv(const std::string& path, const CgFields& f, const FieldsMetadata& meta) {
  const GridSpec& g = f.grid;
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(path + ": cannot write");
    out << fmt::format("# micromacro cg profile: kernel {} width {:.17g} cutoff {:.17g} method {} frames {} source {}\n",
                       meta.kernel, meta.width, meta.cutoff, meta.method, f.frames, meta.source);
    std::vector<std::string> header;
    for (int a = 0; a < 3; ++a)
      if (g.n[a] > 1) header.push_back(std::string(1, "xyz"[a]));
    for (const Field& field : f.fields)
      for (int c = 0; c < field.components; ++c) {
        std::string name = field.name;
        if (field.components == 3) name += std::string("_") + "xyz"[c];
        if (field.components == 9) name += fmt::format("_{}{}", "xyz"[c / 3], "xyz"[c % 3]);
        header.push_back(name);
      }
    out << fmt::format("{}\n", fmt::join(header, ","));
    for (int k = 0; k < g.n[2]; ++k)
      for (int j = 0; j < g.n[1]; ++j)
        for (int i = 0; i < g.n[0]; ++i) {
          const std::size_t node = g.index(i, j, k);
          std::string line;
          const int idx[3] = {i, j, k};
          for (int a = 0; a < 3; ++a)
            if (g.n[a] > 1) line += fmt::format("{:.10g},", g.node(a, idx[a]));
          for (const Field& field : f.fields)
            for (int c = 0; c < field.components; ++c)
              line += fmt::format("{:.10g},", field.values[node * field.components + c]);
          line.back() = '\n';
          out << line;
        }
    if (!out) throw std::runtime_error(path + ": write failed");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace mm::coarse
