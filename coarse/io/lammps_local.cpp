#include "coarse/io/lammps_local.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <map>
#include <sstream>
#include <unordered_map>
#include <vector>

namespace mm::coarse::io {

namespace {

[[noreturn]] void fail(const LammpsFrame& f, const std::string& what) {
  throw ParseError(fmt::format("{}:{}: {}", f.path, f.table_line, what));
}

int column_of(const LammpsFrame& f, const std::string& ref, const std::string& spec) {
  if (!ref.empty() && ref.find_first_not_of("0123456789") == std::string::npos) {
    const int k = ref.size() > 6 ? 0 : std::stoi(ref);
    if (k < 1 || k > static_cast<int>(f.columns.size()))
      fail(f, fmt::format("contact column {} (from `{}`): the table has columns 1..{}", k, spec, f.columns.size()));
    return k - 1;
  }
  const int c = f.column(ref);
  if (c < 0)
    fail(f, fmt::format("contact column `{}` (from `{}`) is not in the header ({})", ref, spec, fmt::join(f.columns, " ")));
  return c;
}

std::vector<std::string> split(const std::string& s, const std::string& seps) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : s) {
    if (seps.find(ch) != std::string::npos) {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

// The fixed column order of LIGGGHTS compute pair/gran/local, from its source and real output.
ContactColumns liggghts_columns(const std::string& keywords, const LammpsFrame& f, const std::string& spec) {
  static const std::vector<std::string> order = {"pos", "vel", "id", "force", "force_normal", "force_tangential",
                                                 "torque", "history", "contactArea", "delta", "contactPoint", "heatFlux"};
  std::map<std::string, int> width = {{"pos", 6}, {"vel", 6}, {"id", 3}, {"force", 3}, {"force_normal", 3},
                                      {"force_tangential", 3}, {"torque", 3}, {"history", 3}, {"contactArea", 1},
                                      {"delta", 1}, {"contactPoint", 3}, {"heatFlux", 1}};
  std::map<std::string, bool> on;
  for (const std::string& k : split(keywords, ", ")) {
    std::string name = k;
    const auto colon = k.find(':');
    if (colon != std::string::npos) {
      name = k.substr(0, colon);
      if (name != "history") fail(f, fmt::format("`{}` in `{}`: only history takes a count", k, spec));
      const std::string count = k.substr(colon + 1);
      if (count.empty() || count.size() > 3 || count.find_first_not_of("0123456789") != std::string::npos)
        fail(f, fmt::format("`{}` in `{}`: expected history:N", k, spec));
      width["history"] = std::stoi(count);
    }
    if (!width.count(name)) fail(f, fmt::format("`{}` in `{}` is not a pair/gran/local keyword ({})", name, spec, fmt::join(order, " ")));
    on[name] = true;
  }
  ContactColumns c;
  int at = 0, total = 0;
  for (const std::string& k : order) total += on[k] ? width[k] : 0;
  if (total != static_cast<int>(f.columns.size()))
    fail(f, fmt::format("pair/gran/local keywords `{}` make {} columns, the table has {}", keywords, total, f.columns.size()));
  for (const std::string& k : order) {
    if (!on[k]) continue;
    if (k == "id") { c.id_i = at; c.id_j = at + 1; }
    if (k == "force") c.force = {at, at + 1, at + 2};
    if (k == "force_normal") c.normal = {at, at + 1, at + 2};
    if (k == "force_tangential") c.tangential = {at, at + 1, at + 2};
    if (k == "delta") c.overlap = at;
    if (k == "contactPoint") c.point = {at, at + 1, at + 2};
    at += width[k];
  }
  if (c.id_i < 0) fail(f, fmt::format("pair/gran/local keywords `{}`: without `id` the contacts cannot be matched to atoms", keywords));
  return c;
}

}  // namespace

ContactColumns resolve_contact_columns(const std::string& spec_in, const LammpsFrame& f) {
  if (spec_in.empty()) {
    try {
      return resolve_contact_columns("lammps-granular", f);
    } catch (const ParseError& e) {
      throw ParseError(std::string(e.what()) + "; this is the default mapping `lammps-granular`: give --columns "
                                                "(or --format liggghts for a pair/gran/local dump)");
    }
  }
  std::string spec = spec_in;
  if (spec == "lammps-granular") spec = "i=c_pl[1] j=c_pl[2] fn=c_pp[2],c_pp[3],c_pp[4] ft=c_pp[5],c_pp[6],c_pp[7]";
  if (spec == "liggghts") spec = "liggghts:pos,vel,id,force,force_normal,force_tangential,torque,history,contactArea,delta";
  if (spec.rfind("liggghts:", 0) == 0) return liggghts_columns(spec.substr(9), f, spec);
  ContactColumns c;
  for (const std::string& item : split(spec, " ;")) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) fail(f, fmt::format("contact columns `{}`: `{}` is not key=COLUMN", spec, item));
    const std::string key = item.substr(0, eq);
    const std::vector<std::string> refs = split(item.substr(eq + 1), ",");
    const std::size_t want = (key == "i" || key == "j" || key == "delta") ? 1 : 3;
    if (want == 3 && key != "f" && key != "fn" && key != "ft" && key != "cp")
      fail(f, fmt::format("contact columns `{}`: unknown key `{}` (i j f fn ft cp delta)", spec, key));
    if (refs.size() != want) fail(f, fmt::format("contact columns `{}`: `{}` needs {} column(s)", spec, key, want));
    std::array<int, 3> idx{-1, -1, -1};
    for (std::size_t k = 0; k < want; ++k) idx[k] = column_of(f, refs[k], spec);
    if (key == "i") c.id_i = idx[0];
    if (key == "j") c.id_j = idx[0];
    if (key == "delta") c.overlap = idx[0];
    if (key == "f") c.force = idx;
    if (key == "fn") c.normal = idx;
    if (key == "ft") c.tangential = idx;
    if (key == "cp") c.point = idx;
  }
  if (c.id_i < 0 || c.id_j < 0) fail(f, fmt::format("contact columns `{}`: need i= and j= (the two atom ids)", spec));
  if (c.force[0] < 0 && c.normal[0] < 0)
    fail(f, fmt::format("contact columns `{}`: need the force, f= or fn= (with ft= for friction)", spec));
  return c;
}

Contacts contacts_from_local(const LammpsFrame& f, const ContactColumns& c, const Snapshot& s,
                             const ReadOptions& options, ContactStats* stats) {
  if (f.step != s.step)
    fail(f, fmt::format("contact frame of step {} paired with atoms of step {}", f.step, s.step));
  std::unordered_map<std::int64_t, std::size_t> index;
  index.reserve(s.particles.size());
  for (std::size_t k = 0; k < s.particles.size(); ++k) index.emplace(s.particles.id[k], k);
  auto id_at = [&](std::size_t row, int col) {
    const double v = f.at(row, static_cast<std::size_t>(col));
    if (v != std::floor(v) || std::abs(v) > 9.0e15)
      throw ParseError(fmt::format("{}: atom id {} is not an integer", f.where(row), v));
    const auto id = static_cast<std::int64_t>(v);
    if (!index.count(id))
      throw ParseError(fmt::format("{}: atom id {} is not in the atom dump ({})", f.where(row), id, s.source));
    return id;
  };
  auto vec = [&](std::size_t row, const std::array<int, 3>& k) {
    return Vec3(f.at(row, k[0]), f.at(row, k[1]), f.at(row, k[2]));
  };
  const bool split_force = c.normal[0] >= 0;
  const bool tangential = c.tangential[0] >= 0;
  Contacts out;
  ContactStats st;
  st.rows = f.rows;
  std::unordered_map<std::uint64_t, std::size_t> seen;  // key of the unordered pair -> contact
  seen.reserve(std::min<std::size_t>(f.rows, 1u << 20));
  for (std::size_t r = 0; r < f.rows; ++r) {
    const std::int64_t i = id_at(r, c.id_i), j = id_at(r, c.id_j);
    if (i == j) throw ParseError(fmt::format("{}: contact of atom {} with itself", f.where(r), i));
    const Vec3 fn = split_force ? vec(r, c.normal) : Vec3::Zero();
    const Vec3 ft = tangential ? vec(r, c.tangential) : Vec3::Zero();
    const Vec3 total = c.force[0] >= 0 ? vec(r, c.force) : Vec3(fn + ft);
    if (!options.keep_zero_force_contacts && total == Vec3::Zero() && fn == Vec3::Zero()) {
      ++st.zero_force;
      continue;
    }
    const std::uint64_t a = static_cast<std::uint64_t>(index[std::min(i, j)]);
    const std::uint64_t b = static_cast<std::uint64_t>(index[std::max(i, j)]);
    if (!seen.emplace((a << 32) ^ b, out.size()).second) {  // the same pair again, as (i,j) or (j,i)
      ++st.duplicates;
      continue;
    }
    out.id_i.push_back(i);
    out.id_j.push_back(j);
    out.force.push_back(total);
    if (split_force) out.force_normal.push_back(fn);
    if (split_force) out.force_tangential.push_back(ft);
    if (c.point[0] >= 0) out.contact_point.push_back(vec(r, c.point));
    if (c.overlap >= 0) out.overlap.push_back(f.at(r, c.overlap));
  }
  if (stats) *stats = st;
  return out;
}

}  // namespace mm::coarse::io
