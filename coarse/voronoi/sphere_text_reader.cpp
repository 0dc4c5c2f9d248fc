#include "coarse/voronoi/sphere_text_reader.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace mm::coarse {

namespace {

// Splits a line into numbers; false if a field is not a finite number.
bool parse_numbers(const std::string& line, std::vector<double>& out) {
  out.clear();
  std::istringstream in(line);
  std::string field;
  while (in >> field) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(field, &used);
    } catch (const std::exception&) {
      return false;
    }
    if (used != field.size() || !std::isfinite(v)) return false;
    out.push_back(v);
  }
  return true;
}

}  // namespace

Snapshot read_sphere_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open", path));
  Snapshot s;
  s.source = path;
  std::string line;
  std::vector<double> v;
  if (!std::getline(in, line) || line.rfind("# box", 0) != 0 || !parse_numbers(line.substr(5), v) ||
      v.size() != 6)
    throw std::runtime_error(fmt::format("{}:1: expected `# box xmin xmax ymin ymax zmin zmax`", path));
  for (int a = 0; a < 3; ++a) {
    s.box.lo[a] = v[2 * a];
    s.box.hi[a] = v[2 * a + 1];
    if (!(s.box.hi[a] > s.box.lo[a]))
      throw std::runtime_error(fmt::format("{}:1: box {} range [{}, {}] is empty", path, "xyz"[a], v[2 * a], v[2 * a + 1]));
  }
  std::size_t columns = 0;
  Particles& p = s.particles;
  for (std::size_t number = 2; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    if (!parse_numbers(line, v) || (v.size() != 4 && v.size() != 5))
      throw std::runtime_error(fmt::format("{}:{}: expected `x y z r` or `id x y z r`, got `{}`", path, number, line));
    if (columns == 0) columns = v.size();
    if (v.size() != columns)
      throw std::runtime_error(fmt::format("{}:{}: {} columns after lines of {}", path, number, v.size(), columns));
    const std::size_t o = columns - 4;
    if (o == 1 && (v[0] != std::floor(v[0]) || std::abs(v[0]) > 9e15))
      throw std::runtime_error(fmt::format("{}:{}: id `{}` is not an integer", path, number, v[0]));
    if (!(v[o + 3] >= 0.0))
      throw std::runtime_error(fmt::format("{}:{}: radius {} is negative", path, number, v[o + 3]));
    p.id.push_back(o == 1 ? static_cast<std::int64_t>(v[0]) : static_cast<std::int64_t>(p.size()));
    p.position.emplace_back(v[o], v[o + 1], v[o + 2]);
    p.radius.push_back(v[o + 3]);
  }
  if (p.size() == 0) throw std::runtime_error(fmt::format("{}: no spheres after the box line", path));
  return s;
}

}  // namespace mm::coarse
