#include "analysis/curves/macro_curves.hpp"

#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <stdexcept>
#include <unordered_map>

#include "coarse/fields/box_average.hpp"
#include "coarse/io/h5md_reader.hpp"
#include "coarse/io/trajectory_reader.hpp"
#include "coarse/trajectory/contact_network.hpp"

namespace mm::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A text table, not a trajectory: judged by its first bytes (HDF5 signature, LAMMPS `ITEM:`, or
// MercuryDPM's leading number line are trajectories; a header of names is a table).
bool looks_like_csv(const std::string& path) {
  if (path.find('*') != std::string::npos) return false;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line.rfind("\x89HDF", 0) == 0 || line.rfind("ITEM:", 0) == 0) return false;
    return line.find(',') != std::string::npos;
  }
  return false;
}

std::string csv_line(const std::vector<double>& values) {
  std::string s;
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (k) s += ',';
    s += fmt::format("{}", values[k]);
  }
  return s + '\n';
}

std::string header(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t k = 0; k < names.size(); ++k) s += (k ? "," : "") + names[k];
  return s + '\n';
}

// Our trajectory's observables series as one table (every series shares the step axis).
std::string observables_csv(const coarse::H5mdReader& r) {
  const std::vector<std::string> names = r.observable_names();
  std::vector<coarse::H5mdReader::Series> series;
  for (const auto& n : names) series.push_back(r.read_observable(n));
  std::size_t rows = series.front().step.size();
  for (const auto& s : series) rows = std::min(rows, s.step.size());  // a killed writer's last row
  std::vector<std::string> cols = {"step", "time"};
  cols.insert(cols.end(), names.begin(), names.end());
  std::string text = header(cols);
  for (std::size_t row = 0; row < rows; ++row) {
    std::vector<double> v = {static_cast<double>(series.front().step[row]), series.front().time[row]};
    for (const auto& s : series) v.push_back(s.value[row]);
    text += csv_line(v);
  }
  return text;
}

}  // namespace

const std::vector<std::string>& macro_curve_columns() {
  static const std::vector<std::string> names = {
      "step", "time", "nu", "p", "p_star", "p_kinetic", "p_contact", "contacts", "c", "c4_star",
      "n4_fraction", "c_rattler_free", "nonrattler_fraction", "f0", "f1", "f2", "f3", "f4", "f5",
      "f6plus"};
  return names;
}

std::vector<double> macro_row(const coarse::Snapshot& s, const MacroOptions& o) {
  if (!s.contacts)
    throw std::runtime_error(fmt::format(
        "{}: no contacts in this frame: the curves need a contact list (a LAMMPS/LIGGGHTS dump "
        "local, MercuryDPM .fstat, or our trajectory.h5 with contacts)", s.source));
  // nu and the stress as `cg --global` gives them; the kinetic part is LAMMPS's sum m v v.
  const coarse::BoxAverage box = coarse::box_average(s, {.subtract_mean_velocity = false});
  const auto& P = s.particles;
  const std::size_t n = P.size();
  if (P.radius.size() != n)  // nu and P* = P 2<a>/k need them: without, both came out 0
    throw std::runtime_error(fmt::format("{}: {} particles but {} radii: the curves need each particle's radius",
                                         s.source, n, P.radius.size()));
  double mean_radius = 0.0;
  for (double a : P.radius) mean_radius += a;
  mean_radius /= n ? static_cast<double>(n) : 1.0;
  const coarse::Contacts& c = *s.contacts;
  std::unordered_map<std::int64_t, std::uint32_t> index;
  index.reserve(n);
  for (std::size_t k = 0; k < n; ++k) index.emplace(P.id[k], static_cast<std::uint32_t>(k));
  std::vector<std::uint32_t> ci(c.size()), cj(c.size());
  for (std::size_t k = 0; k < c.size(); ++k) {
    const auto a = index.find(c.id_i[k]), b = index.find(c.id_j[k]);
    if (a == index.end() || b == index.end())
      throw std::runtime_error(fmt::format("{}: contact {} joins particle ids {} and {}, not both in "
                                           "the frame", s.source, k, c.id_i[k], c.id_j[k]));
    ci[k] = a->second;
    cj[k] = b->second;
  }
  const double p_contact = box.contact_stress.trace() / 3.0;
  const double p_kinetic = P.has_velocity() ? box.kinetic_stress.trace() / 3.0 : kNaN;
  const double p = box.stress.trace() / 3.0;
  const double k_star = o.k / (2.0 * mean_radius);
  const coarse::CoordinationStats st = coarse::coordination_stats(n, ci, cj, o.min_contacts);
  std::vector<double> row = {static_cast<double>(s.step), s.time, box.volume_fraction, p, p / k_star,
                             p_kinetic, p_contact, static_cast<double>(c.size()), st.c, st.c4_star,
                             st.n4_fraction, st.c_rattler_free, st.nonrattler_fraction};
  row.insert(row.end(), st.fraction.begin(), st.fraction.end());
  return row;
}

std::string macro_curve_csv(const std::string& path, const MacroOptions& o) {
  const bool h5 = o.read.format == coarse::io::DumpFormat::h5md ||
                  (o.read.format == coarse::io::DumpFormat::automatic && coarse::is_h5md_file(path));
  if (h5 && o.use_observables) {
    const coarse::H5mdReader reader(path);
    if (!reader.observable_names().empty()) return observables_csv(reader);
  }
  std::string text = header(macro_curve_columns());
  auto source = coarse::io::open_trajectory(path, o.read);
  coarse::Snapshot s;
  std::size_t frames = 0;
  while (source->next(s)) {
    text += csv_line(macro_row(s, o));
    ++frames;
  }
  if (frames == 0) throw std::runtime_error(fmt::format("{}: no frames", path));
  return text;
}

CsvTable load_curve_table(const std::string& path, const MacroOptions& o) {
  if (looks_like_csv(path)) return CsvTable::read(path);
  return CsvTable::parse(macro_curve_csv(path, o), path);
}

}  // namespace mm::analysis
