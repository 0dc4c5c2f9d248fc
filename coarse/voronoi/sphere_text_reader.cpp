#include "coarse/voronoi/sphere_text_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string_view>
#include <vector>

#include <sys/stat.h>

namespace mm::coarse {

namespace {

// The whole file in one string: the lines are then views into it (no stream, no copy per line).
std::string slurp(const std::string& path) {
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw std::runtime_error(fmt::format("{}: cannot open", path));
  std::string text;
  struct stat st;
  if (fstat(fileno(f.get()), &st) == 0 && S_ISREG(st.st_mode)) text.reserve(static_cast<std::size_t>(st.st_size));
  char chunk[1 << 16];
  for (std::size_t got; (got = std::fread(chunk, 1, sizeof chunk, f.get())) > 0;) text.append(chunk, got);
  if (std::ferror(f.get())) throw std::runtime_error(fmt::format("{}: cannot read", path));
  return text;
}

// The characters std::istream >> std::string stops at (isspace in the "C" locale).
bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r'; }

// One field as std::stod read it before (whole field consumed, finite). std::from_chars gives the
// same correctly rounded double for a plain decimal; everything else (zero and subnormal results,
// which strtod may flag as underflow, '+', hex, inf, nan, out of range) is decided by std::stod.
bool parse_number(std::string_view field, double& v) {
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, v);
  if (ec == std::errc() && ptr == end && std::isnormal(v)) return true;
  const std::string copy(field);
  std::size_t used = 0;
  try {
    v = std::stod(copy, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == copy.size() && std::isfinite(v);
}

// Splits a line into numbers; false if a field is not a finite number.
bool parse_numbers(std::string_view line, std::vector<double>& out) {
  out.clear();
  std::size_t i = 0;
  const std::size_t n = line.size();
  for (;;) {
    while (i < n && is_space(line[i])) ++i;
    if (i == n) return true;
    const std::size_t start = i;
    while (i < n && !is_space(line[i])) ++i;
    double v = 0.0;
    if (!parse_number(line.substr(start, i - start), v)) return false;
    out.push_back(v);
  }
}

}  // namespace

Snapshot read_sphere_text(const std::string& path) {
  const std::string text = slurp(path);
  const std::string_view all(text);
  Snapshot s;
  s.source = path;
  std::size_t pos = 0;
  // std::getline semantics: lines end at '\n'; a last line without one still counts.
  auto next_line = [&](std::string_view& line) {
    if (pos >= all.size()) return false;
    std::size_t end = all.find('\n', pos);
    if (end == std::string_view::npos) end = all.size();
    line = all.substr(pos, end - pos);
    pos = end + 1;
    return true;
  };
  std::string_view line;
  std::vector<double> v;
  if (!next_line(line) || line.rfind("# box", 0) != 0 || !parse_numbers(line.substr(5), v) || v.size() != 6)
    throw std::runtime_error(fmt::format("{}:1: expected `# box xmin xmax ymin ymax zmin zmax`", path));
  for (int a = 0; a < 3; ++a) {
    s.box.lo[a] = v[2 * a];
    s.box.hi[a] = v[2 * a + 1];
    if (!(s.box.hi[a] > s.box.lo[a]))
      throw std::runtime_error(fmt::format("{}:1: box {} range [{}, {}] is empty", path, "xyz"[a], v[2 * a], v[2 * a + 1]));
  }
  std::size_t columns = 0;
  Particles& p = s.particles;
  const std::size_t lines = static_cast<std::size_t>(std::count(all.begin(), all.end(), '\n')) + 1;
  p.id.reserve(lines);
  p.position.reserve(lines);
  p.radius.reserve(lines);
  for (std::size_t number = 2; next_line(line); ++number) {
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string_view::npos || line[first] == '#') continue;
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
