#include "sim/engine/initial_packing.hpp"

#include "coarse/io/h5md_reader.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace mm::sim {

InitialState random_packing(const ParticleSpec& spec, bool rotation) {
  InitialState s;
  const std::size_t n = static_cast<std::size_t>(spec.count);
  Particles& p = s.particles;
  p.resize(n, rotation);
  std::mt19937_64 rng(spec.seed);
  std::uniform_real_distribution<double> radius(spec.radius_min, spec.radius_max);
  double volume = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    p.radius[i] = radius(rng);
    volume += 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius[i], 3);
    p.id[i] = static_cast<std::int64_t>(i + 1);
  }
  s.box_length = std::cbrt(volume / spec.initial_volume_fraction);
  std::uniform_real_distribution<double> coordinate(0.0, s.box_length);
  for (std::size_t i = 0; i < n; ++i) {
    p.x[i] = coordinate(rng);
    p.y[i] = coordinate(rng);
    p.z[i] = coordinate(rng);
  }
  p.set_solid_spheres(spec.density);
  return s;
}

namespace {
// A line's first word as an atom id; false for a section header ("Velocities") or other text.
bool atom_id(const std::string& word, long long& id) {
  const char* end = word.data() + word.size();
  const auto [ptr, ec] = std::from_chars(word.data(), end, id);
  return ec == std::errc() && ptr == end;
}

// A radius and a mass the engine can divide by: a bad one would run, or fail far from its cause.
bool usable(double radius, double mass) {
  return std::isfinite(radius) && radius > 0 && std::isfinite(mass) && mass > 0;
}
}  // namespace

InitialState read_lammps_data(const std::string& path, bool rotation) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open LAMMPS data file", path));
  std::string line;
  long long atoms = -1;
  int atoms_line = 0;
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  bool have_bounds[3] = {false, false, false};
  int number = 0;
  auto fail = [&](const std::string& what) {
    throw std::runtime_error(fmt::format("{}:{}: {}", path, number, what));
  };
  std::getline(in, line);  // title line
  ++number;
  while (std::getline(in, line)) {
    ++number;
    const std::string body = line.substr(0, line.find('#'));
    std::istringstream ls(body);
    std::string a, b, c, d;
    ls >> a >> b >> c >> d;
    if (a.empty()) continue;
    if (b == "atoms") {
      atoms = std::stoll(a);
      atoms_line = number;
    } else if (c == "xlo" || c == "ylo" || c == "zlo") {
      const int axis = c[0] - 'x';
      lo[axis] = std::stod(a);
      hi[axis] = std::stod(b);
      have_bounds[axis] = true;
    } else if (d == "xy" || c == "xy" || b == "xy") {  // `xy xz yz` after its three tilt factors
      fail("a triclinic box (`xy xz yz` line): not supported, the engine simulates a periodic cube");
    } else if (a == "Atoms") {
      if (!c.empty() && c != "sphere") fail(fmt::format("atom style `{}`: need `sphere`", c));
      break;
    }
  }
  if (atoms <= 0) fail("no `N atoms` line before the Atoms section");
  if (!(have_bounds[0] && have_bounds[1] && have_bounds[2])) fail("missing box bounds");
  const double L = hi[0] - lo[0];
  for (int a = 1; a < 3; ++a)
    if (std::abs((hi[a] - lo[a]) - L) > 1e-9 * L) fail("the box is not a cube");
  InitialState s;
  s.box_length = L;
  Particles& p = s.particles;
  const std::size_t n = static_cast<std::size_t>(atoms);
  p.resize(n, rotation);
  std::unordered_map<long long, int> line_of_id;  // ids must be unique: outputs and contacts name them
  const std::string count = fmt::format("the `{} atoms` of line {}", atoms, atoms_line);
  std::size_t read = 0;
  while (read < n && std::getline(in, line)) {
    ++number;
    const std::string body = line.substr(0, line.find('#'));
    std::istringstream ls(body);
    std::string first;
    long long id = 0;
    int type = 0;
    double diameter = 0, density = 0, x = 0, y = 0, z = 0;
    if (!(ls >> first)) continue;  // blank line
    if (!atom_id(first, id)) fail(fmt::format("the Atoms section ends after {} of {}", read, count));
    if (!(ls >> type >> diameter >> density >> x >> y >> z))
      fail("expected `id type diameter density x y z` (atom_style sphere)");
    const double radius = 0.5 * diameter;
    const double mass = density * 4.0 / 3.0 * std::numbers::pi * std::pow(radius, 3);
    if (!usable(radius, mass))
      fail(fmt::format("atom id {}: diameter {} and density {} must be positive and finite (mass {})", id,
                       diameter, density, mass));
    if (const auto [at, fresh] = line_of_id.emplace(id, number); !fresh)
      fail(fmt::format("atom id {} again (first at line {}): ids must be unique", id, at->second));
    p.id[read] = id;
    p.radius[read] = radius;
    p.x[read] = x - lo[0];
    p.y[read] = y - lo[1];
    p.z[read] = z - lo[2];
    p.mass[read] = mass;
    ++read;
  }
  if (read != n) fail(fmt::format("the file ends after {} of {}", read, count));
  // One more atom line would be one the header does not count: refused, not dropped.
  while (std::getline(in, line)) {
    ++number;
    std::istringstream ls(line.substr(0, line.find('#')));
    std::string first;
    long long id = 0;
    if (!(ls >> first)) continue;
    if (atom_id(first, id)) fail(fmt::format("more atom lines than {}", count));
    break;
  }
  p.set_inverse_masses();
  return s;
}

InitialState read_trajectory_state(const std::string& path, bool rotation) {
  const coarse::H5mdReader reader(path);
  if (reader.frame_count() == 0) throw std::runtime_error(fmt::format("{}: no frames", path));
  const coarse::Snapshot snap = reader.read_frame(reader.frame_count() - 1);
  const coarse::Vec3 l = snap.box.lengths();
  if (std::abs(l.x() - l.y()) > 1e-9 * l.x() || std::abs(l.x() - l.z()) > 1e-9 * l.x())
    throw std::runtime_error(fmt::format("{}: the box of the last frame is not a cube", path));
  const std::size_t n = snap.particles.size();
  if (snap.particles.radius.size() != n || snap.particles.mass.size() != n)
    throw std::runtime_error(fmt::format("{}: the trajectory has no radius or mass", path));
  InitialState s;
  s.box_length = l.x();
  Particles& p = s.particles;
  p.resize(n, rotation);
  // The reader has refused a radius or mass that is not positive and finite, and repeated ids.
  for (std::size_t i = 0; i < n; ++i) {
    p.id[i] = snap.particles.id.empty() ? static_cast<std::int64_t>(i + 1) : snap.particles.id[i];
    p.radius[i] = snap.particles.radius[i];
    p.mass[i] = snap.particles.mass[i];
    const coarse::Vec3 x = snap.particles.position[i] - snap.box.lo;
    p.x[i] = x.x();
    p.y[i] = x.y();
    p.z[i] = x.z();
    if (snap.particles.has_velocity()) {
      p.vx[i] = snap.particles.velocity[i].x();
      p.vy[i] = snap.particles.velocity[i].y();
      p.vz[i] = snap.particles.velocity[i].z();
    }
    if (rotation && snap.particles.has_angular_velocity()) {
      p.wx[i] = snap.particles.angular_velocity[i].x();
      p.wy[i] = snap.particles.angular_velocity[i].y();
      p.wz[i] = snap.particles.angular_velocity[i].z();
    }
  }
  p.set_inverse_masses();
  return s;
}

InitialState replicate(const InitialState& state, std::int64_t n) {
  if (n < 1) throw std::invalid_argument(fmt::format("[particles] replicate = {}: needs >= 1", n));
  const Particles& from = state.particles;
  const std::size_t count = from.size();
  // In doubles: n^3 times the count must not wrap before it is compared.
  const double total = static_cast<double>(count) * static_cast<double>(n) * static_cast<double>(n) * static_cast<double>(n);
  if (total > static_cast<double>(kMaxParticles))
    throw std::invalid_argument(fmt::format("[particles] replicate = {}: {}^3 copies of {} particles are {:.6g} "
                                            "particles, more than the {} a scene may have (as `count`)",
                                            n, n, count, total, kMaxParticles));
  const auto copies = static_cast<std::size_t>(n * n * n);
  // Copy c's ids are the original's shifted by c times their span: unique for any ids (0 or negative too).
  std::int64_t id_span = 0;
  if (count) {
    const auto [lo, hi] = std::minmax_element(from.id.begin(), from.id.end());
    id_span = *hi - *lo + 1;
  }
  InitialState out;
  out.box_length = state.box_length * static_cast<double>(n);
  Particles& p = out.particles;
  p.resize(count * copies, from.has_rotation());
  // Arrays copied as they are; positions shifted per copy (inv_inertia is empty without rotation).
  const auto source = Particles::double_arrays(from);
  const auto target = Particles::double_arrays(p);
  std::size_t copy = 0;
  for (std::int64_t a = 0; a < n; ++a)
    for (std::int64_t b = 0; b < n; ++b)
      for (std::int64_t c = 0; c < n; ++c, ++copy) {
        const std::size_t first = copy * count;
        for (std::size_t k = 0; k < source.size(); ++k)
          if (!source[k].second->empty())
            std::copy(source[k].second->begin(), source[k].second->end(),
                      target[k].second->begin() + static_cast<std::ptrdiff_t>(first));
        const double shift[3] = {a * state.box_length, b * state.box_length, c * state.box_length};
        for (std::size_t i = 0; i < count; ++i) {
          p.x[first + i] += shift[0];
          p.y[first + i] += shift[1];
          p.z[first + i] += shift[2];
          p.id[first + i] = from.id[i] + static_cast<std::int64_t>(copy) * id_span;
        }
      }
  return out;
}

namespace {
bool named_like_hdf5(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".h5" || ext == ".hdf5" || ext == ".h5md";
}
}  // namespace

InitialState read_initial_state(const std::string& path, bool rotation) {
  if (coarse::is_h5md_file(path)) return read_trajectory_state(path, rotation);
  // The content decides: a file with the HDF5 signature is never a LAMMPS data file, and the text
  // reader's complaint about a damaged one would mislead. One named like HDF5 without the
  // signature is read as a data file when it is one (a misnamed data file), else reported as a
  // damaged HDF5 file.
  if (!coarse::has_hdf5_signature(path)) {
    try {
      return read_lammps_data(path, rotation);
    } catch (const std::exception&) {
      if (!named_like_hdf5(path)) throw;
    }
  }
  try {  // the reader names what a readable HDF5 file lacks (no /h5md group, ...)
    const coarse::H5mdReader probe(path);
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find("not a readable HDF5 file") == std::string::npos) throw;
  }
  throw std::runtime_error(fmt::format("{}: not a readable HDF5 file (truncated or corrupt?)", path));
}

}  // namespace mm::sim
