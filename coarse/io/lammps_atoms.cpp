#include "coarse/io/lammps_atoms.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numeric>
#include <unordered_set>

namespace mm::coarse::io {

namespace {

[[noreturn]] void fail(const LammpsFrame& f, const std::string& what) {
  throw ParseError(fmt::format("{}:{}: {}", f.path, f.table_line, what));
}

// Indices of a column triple like vx vy vz; {-1,-1,-1} when absent, error when partial.
std::array<int, 3> triple(const LammpsFrame& f, const char* a, const char* b, const char* c) {
  std::array<int, 3> idx{f.column(a), f.column(b), f.column(c)};
  const int found = (idx[0] >= 0) + (idx[1] >= 0) + (idx[2] >= 0);
  if (found != 0 && found != 3) fail(f, fmt::format("columns {} {} {}: only {} of the three are present", a, b, c, found));
  return idx;
}

std::int64_t integer_value(const LammpsFrame& f, std::size_t row, int col, const char* what) {
  const double v = f.at(row, static_cast<std::size_t>(col));
  if (v != std::floor(v) || std::abs(v) > 9.0e15)
    throw ParseError(fmt::format("{}: {} {} is not an integer", f.where(row), what, v));
  return static_cast<std::int64_t>(v);
}

}  // namespace

Snapshot snapshot_from_atoms(const LammpsFrame& f, const ReadOptions& options) {
  Snapshot s;
  s.step = f.step;
  s.time = f.time.value_or(0.0);
  s.box = f.box;
  s.source = fmt::format("{} (step {}, line {})", f.path, f.step, f.first_line);
  const int cid = f.column("id");
  if (cid < 0) fail(f, "no `id` column: the atom dump needs ids to match contacts and frames");
  const int ctype = f.column("type");
  std::array<int, 3> cpos = triple(f, "x", "y", "z");
  if (cpos[0] < 0) { cpos = triple(f, "xu", "yu", "zu"); }
  if (cpos[0] < 0) { cpos = triple(f, "xs", "ys", "zs"); }
  if (cpos[0] < 0) cpos = triple(f, "xsu", "ysu", "zsu");
  if (cpos[0] < 0) fail(f, "no positions: expected columns x y z, xu yu zu, xs ys zs or xsu ysu zsu");
  const std::array<int, 3> cvel = triple(f, "vx", "vy", "vz");
  const std::array<int, 3> comega = triple(f, "omegax", "omegay", "omegaz");
  const int crad = f.column("radius"), cdia = f.column("diameter"), cmass = f.column("mass");
  // 0 is "not given" (ReadOptions); anything else must be a usable value
  if (options.radius != 0.0 && !(options.radius > 0.0 && std::isfinite(options.radius)))
    fail(f, fmt::format("--radius {} is not a positive number", options.radius));
  if (options.density != 0.0 && !(options.density > 0.0 && std::isfinite(options.density)))
    fail(f, fmt::format("--density {} is not a positive number", options.density));
  if (crad < 0 && cdia < 0 && !(options.radius > 0.0))
    fail(f, "no `radius` or `diameter` column: give the particle radius (--radius)");
  if (cmass < 0 && !(options.density > 0.0))
    fail(f, "no `mass` column: give the material density (--density) to compute masses from radii");

  const std::size_t n = f.rows;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::vector<std::int64_t> ids(n);
  for (std::size_t r = 0; r < n; ++r) ids[r] = integer_value(f, r, cid, "id");
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
  for (std::size_t k = 1; k < n; ++k)
    if (ids[order[k]] == ids[order[k - 1]])
      throw ParseError(fmt::format("{}: id {} appears twice (also at {})", f.where(order[k]), ids[order[k]], f.where(order[k - 1])));

  Particles& p = s.particles;
  p.id.reserve(n);
  p.position.reserve(n);
  p.radius.reserve(n);
  p.mass.reserve(n);
  const Vec3 L = f.box.lengths();
  const bool scaled = cpos[0] == f.column("xs") || cpos[0] == f.column("xsu");
  for (const std::size_t r : order) {
    p.id.push_back(ids[r]);
    Vec3 x(f.at(r, cpos[0]), f.at(r, cpos[1]), f.at(r, cpos[2]));
    if (scaled) {  // x = lo + h * s with the upper-triangular cell matrix h
      x = Vec3(f.box.lo.x() + x.x() * L.x() + x.y() * f.box.xy + x.z() * f.box.xz,
               f.box.lo.y() + x.y() * L.y() + x.z() * f.box.yz, f.box.lo.z() + x.z() * L.z());
    }
    p.position.push_back(x);
    if (cvel[0] >= 0) p.velocity.emplace_back(f.at(r, cvel[0]), f.at(r, cvel[1]), f.at(r, cvel[2]));
    if (comega[0] >= 0) p.angular_velocity.emplace_back(f.at(r, comega[0]), f.at(r, comega[1]), f.at(r, comega[2]));
    const double a = crad >= 0 ? f.at(r, crad) : cdia >= 0 ? 0.5 * f.at(r, cdia) : options.radius;
    if (!(a > 0.0)) throw ParseError(fmt::format("{}: radius {} of atom {} is not positive", f.where(r), a, ids[r]));
    p.radius.push_back(a);
    const double m = cmass >= 0 ? f.at(r, cmass) : options.density * 4.0 / 3.0 * M_PI * a * a * a;
    if (!(m > 0.0)) throw ParseError(fmt::format("{}: mass {} of atom {} is not positive", f.where(r), m, ids[r]));
    p.mass.push_back(m);
    if (ctype >= 0) {
      const std::int64_t t = integer_value(f, r, ctype, "type");
      if (t < 0 || t > 1000000) throw ParseError(fmt::format("{}: atom type {} out of range", f.where(r), t));
      p.type.push_back(static_cast<int>(t));
    }
  }
  return s;
}

}  // namespace mm::coarse::io
