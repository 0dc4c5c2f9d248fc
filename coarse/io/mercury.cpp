#include "coarse/io/mercury.hpp"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <optional>
#include <unordered_set>

#include "coarse/io/text_source.hpp"

namespace mm::coarse::io {

namespace {

namespace fs = std::filesystem;

// `stem.ext` beside a file, when it exists (also with .gz appended).
std::string sibling(const std::string& path, const std::string& ext) {
  fs::path p(path);
  if (p.extension() == ".gz") p.replace_extension();
  p.replace_extension(ext);
  if (fs::exists(p)) return p.string();
  if (fs::exists(p.string() + ".gz")) return p.string() + ".gz";
  return "";
}

bool same_time(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(a)); }

// One .fstat snapshot: 3 `#` lines (time, box, radii), then contact lines until the next `#`.
struct FstatSnapshot {
  double time = 0.0;
  std::size_t line = 0;
  std::vector<std::array<double, 16>> rows;
};

class FstatReader {
 public:
  explicit FstatReader(const std::string& path) : src_(path) {}
  bool next(FstatSnapshot& snap) {
    std::string_view line;
    if (pending_.empty()) {
      do {
        if (!src_.next(line)) return false;
      } while (line.find_first_not_of(" \t") == std::string_view::npos);
      pending_ = std::string(line);
    }
    snap = FstatSnapshot{};
    snap.line = src_.line_number();
    split_tokens(pending_, tok_);
    if (tok_.size() < 2 || tok_[0] != "#") src_.fail("expected the `# time ...` line that starts an fstat snapshot");
    snap.time = parse_double(src_, tok_[1], "fstat snapshot time");
    for (int k = 0; k < 2; ++k) {
      split_tokens(src_.expect("a `#` header line of the fstat snapshot"), tok_);
      if (tok_.empty() || tok_[0] != "#") src_.fail("expected the second/third `#` header line of the fstat snapshot");
    }
    pending_.clear();
    while (src_.next(line)) {
      split_tokens(line, tok_);
      if (tok_.empty()) continue;
      if (tok_[0] == "#") { pending_ = std::string(line); break; }
      if (tok_.size() != 16) src_.fail(fmt::format("{} values; an fstat contact line has 16 (time i j cx cy cz delta deltat fn ft nx ny nz tx ty tz)", tok_.size()));
      std::array<double, 16> r{};
      for (int c = 0; c < 16; ++c) r[c] = parse_double(src_, tok_[c], "fstat value");
      snap.rows.push_back(r);
      rows_line_.push_back(src_.line_number());
    }
    return true;
  }
  TextSource& source() { return src_; }
  std::vector<std::size_t> rows_line_;  // line numbers of the rows of the last snapshot (cleared by caller)

 private:
  TextSource src_;
  std::string pending_;
  std::vector<std::string_view> tok_;
};

Contacts fstat_contacts(const FstatSnapshot& snap, const Snapshot& s, const std::string& path,
                        const std::vector<std::size_t>& lines, MercuryReport& rep) {
  Contacts c;
  const auto n = static_cast<std::int64_t>(s.particles.size());
  std::unordered_set<std::uint64_t> seen;
  for (std::size_t k = 0; k < snap.rows.size(); ++k) {
    const auto& r = snap.rows[k];
    ++rep.contact_lines;
    const double di = r[1], dj = r[2];
    if (di != std::floor(di) || dj != std::floor(dj) || std::abs(di) > 9e15 || std::abs(dj) > 9e15)
      throw ParseError(fmt::format("{}:{}: particle indices {} {} are not integers", path, lines[k], di, dj));
    const auto i = static_cast<std::int64_t>(di), j = static_cast<std::int64_t>(dj);
    if (j < 0 || i < 0) { ++rep.wall_contacts; continue; }  // negative index: a wall
    if (i >= n || j >= n)
      throw ParseError(fmt::format("{}:{}: particle {} or {} is not in the .data snapshot of {} particles", path, lines[k], i, j, n));
    if (!seen.insert((static_cast<std::uint64_t>(std::min(i, j)) << 32) | static_cast<std::uint64_t>(std::max(i, j))).second)
      continue;  // every contact is listed twice, (i,j) and (j,i)
    // n is the unit vector from j to i; fn n + ft t is the force on i by j (docs/dump-formats.md)
    const Vec3 normal(r[10], r[11], r[12]), tangent(r[13], r[14], r[15]);
    c.id_i.push_back(i);
    c.id_j.push_back(j);
    c.force_normal.push_back(r[8] * normal);
    c.force_tangential.push_back(r[9] * tangent);
    c.force.push_back(r[8] * normal + r[9] * tangent);
    c.contact_point.emplace_back(r[3], r[4], r[5]);
    c.overlap.push_back(r[6]);
  }
  return c;
}

}  // namespace

MercuryRestart read_mercury_restart(const std::string& path) {
  TextSource src(path);
  MercuryRestart out;
  std::vector<std::string_view> tok;
  std::string_view line;
  auto value_after = [&](std::string_view key, std::size_t from) -> double {
    for (std::size_t k = from; k + 1 < tok.size(); ++k)
      if (tok[k] == key) return parse_double(src, tok[k + 1], key);
    src.fail(fmt::format("expected `{} VALUE` on this line", key));
  };
  bool have_box = false, in_boundaries = false;
  std::size_t boundaries_left = 0;
  out.box.periodic = {false, false, false};
  while (src.next(line)) {
    split_tokens(line, tok);
    if (tok.empty()) continue;
    if (tok[0] == "xMin") {
      out.box.lo = Vec3(value_after("xMin", 0), value_after("yMin", 0), value_after("zMin", 0));
      out.box.hi = Vec3(value_after("xMax", 0), value_after("yMax", 0), value_after("zMax", 0));
      have_box = true;
    } else if (tok[0] == "timeStep") {
      out.time_step = value_after("timeStep", 0);
    } else if (tok.size() >= 4 && tok[0].size() > 7 && tok[0].substr(tok[0].size() - 7) == "Species" && tok[1] == "id") {
      const double rho = value_after("density", 2);
      if (!(rho > 0.0)) src.fail(fmt::format("species density {} is not positive", rho));
      out.species_density.push_back(rho);
    } else if (tok[0] == "Boundaries" && tok.size() == 2) {
      const std::int64_t nb = parse_int(src, tok[1], "number of boundaries");
      if (nb < 0) src.fail(fmt::format("negative number of boundaries {}", nb));
      boundaries_left = static_cast<std::size_t>(nb);
      in_boundaries = boundaries_left > 0;
    } else if (in_boundaries) {
      out.boundaries.emplace_back(tok[0]);
      if (tok[0] == "PeriodicBoundary") {
        // PeriodicBoundary id N normal nx ny nz ...: periodic along the normal's axis
        for (std::size_t k = 0; k + 3 < tok.size(); ++k)
          if (tok[k] == "normal")
            for (int a = 0; a < 3; ++a)
              if (parse_double(src, tok[k + 1 + a], "boundary normal") != 0.0) out.box.periodic[a] = true;
      } else if (tok[0] == "StressStrainControlBoundary") {
        out.box.periodic = {true, true, true};  // it wraps the domain in all three directions
      } else if (tok[0] == "LeesEdwardsBoundary") {
        src.fail("LeesEdwardsBoundary: sheared periodic images are not supported (minimum image needs the shift)");
      }
      if (--boundaries_left == 0) in_boundaries = false;
    } else if (tok[0] == "BaseParticle" || tok[0] == "SphericalParticle") {
      const double did = value_after("id", 1), dsp = value_after("indSpecies", 1);
      // range checks before the casts: a double outside the integer range is undefined behaviour
      if (!(did >= 0 && did <= static_cast<double>(src.max_lines(20))) || did != std::floor(did))
        src.fail(fmt::format("particle id {} is not an index this file can hold", did));
      if (!(dsp >= 0 && dsp < 1e6) || dsp != std::floor(dsp)) src.fail(fmt::format("indSpecies {} is not a species index", dsp));
      const auto id = static_cast<std::int64_t>(did);
      const auto sp = static_cast<int>(dsp);
      if (out.particle_species.size() <= static_cast<std::size_t>(id)) out.particle_species.resize(id + 1, -1);
      out.particle_species[id] = sp;
    }
  }
  if (!have_box) throw ParseError(fmt::format("{}: no `xMin ... zMax` line: not a MercuryDPM restart file", path));
  if (out.species_density.empty()) throw ParseError(fmt::format("{}: no species with a density", path));
  return out;
}

struct MercurySource::Impl {
  std::string data_path;
  ReadOptions options;
  MercuryReport rep;
  MercuryRestart restart;
  bool have_restart = false;
  TextSource src;
  std::unique_ptr<FstatReader> fstat;
  std::optional<FstatSnapshot> pending;  // fstat snapshot read but not yet matched
  bool fstat_done = false;
  std::vector<std::string_view> tok;

  Impl(const std::string& path, const ReadOptions& o) : data_path(path), options(o), src(path) {}

  double density_of(std::size_t id) const {
    if (options.density > 0.0) return options.density;
    if (restart.species_density.empty())
      throw ParseError(fmt::format("{}: no .restart beside it for the species density: give --density", data_path));
    if (restart.species_density.size() == 1) return restart.species_density[0];
    if (id < restart.particle_species.size() && restart.particle_species[id] >= 0 &&
        static_cast<std::size_t>(restart.particle_species[id]) < restart.species_density.size())
      return restart.species_density[restart.particle_species[id]];
    throw ParseError(fmt::format("{}: particle {} has no species in {}: give --density", data_path, id, rep.restart));
  }

  bool next_fstat() {
    if (!fstat || fstat_done) return false;
    FstatSnapshot f;
    fstat->rows_line_.clear();
    if (!fstat->next(f)) { fstat_done = true; return false; }
    pending = std::move(f);
    return true;
  }

  // Contacts of the fstat snapshot at the time of s, skipping (and counting) earlier ones.
  void attach_contacts(Snapshot& s) {
    for (;;) {
      if (!pending && !next_fstat()) return;
      if (same_time(pending->time, s.time)) {
        s.contacts = fstat_contacts(*pending, s, rep.fstat, fstat->rows_line_, rep);
        pending.reset();
        return;
      }
      if (pending->time > s.time) return;  // belongs to a later .data snapshot
      ++rep.unpaired;
      pending.reset();
    }
  }

  bool next(Snapshot& s) {
    std::string_view line;
    do {
      if (!src.next(line)) {
        while (pending || next_fstat()) { ++rep.unpaired; pending.reset(); }
        if (rep.snapshots == 0) throw ParseError(fmt::format("{}: no snapshot", data_path));
        return false;
      }
      split_tokens(line, tok);
    } while (tok.empty());
    if (tok.size() == 6) src.fail("2D MercuryDPM data (header N time xmin ymin xmax ymax): only 3D is supported");
    if (tok.size() != 8) src.fail(fmt::format("{} values; a .data snapshot header has 8 (N time xmin ymin zmin xmax ymax zmax)", tok.size()));
    const std::int64_t n = parse_int(src, tok[0], "number of particles");
    if (n < 0 || static_cast<std::size_t>(n) > src.max_lines(28))
      src.fail(fmt::format("header says {} particles but the file can hold at most {}", n, src.max_lines(28)));
    s = Snapshot{};
    s.time = parse_double(src, tok[1], "time");
    for (int a = 0; a < 3; ++a) {
      s.box.lo[a] = parse_double(src, tok[2 + a], "xmin/ymin/zmin");
      s.box.hi[a] = parse_double(src, tok[5 + a], "xmax/ymax/zmax");
      if (!(s.box.hi[a] > s.box.lo[a])) src.fail(fmt::format("box axis {}: max {} not above min {}", "xyz"[a], s.box.hi[a], s.box.lo[a]));
    }
    s.box.periodic = have_restart ? restart.box.periodic : std::array<bool, 3>{false, false, false};
    const double steps = restart.time_step > 0.0 ? s.time / restart.time_step : static_cast<double>(rep.snapshots);
    if (!(std::abs(steps) < 9e15)) src.fail(fmt::format("time {} / time step {} is not a step number", s.time, restart.time_step));
    s.step = std::llround(steps);
    s.source = fmt::format("{}:{} (t = {})", data_path, src.line_number(), s.time);
    Particles& p = s.particles;
    const auto count = static_cast<std::size_t>(n);
    for (auto* v : {&p.position, &p.velocity, &p.angular_velocity}) v->reserve(count);
    for (std::size_t k = 0; k < count; ++k) {
      split_tokens(src.expect(fmt::format("particle {} of {}", k + 1, count).c_str()), tok);
      if (tok.size() != 14) src.fail(fmt::format("{} values; a particle line has 14 (x y z vx vy vz r ox oy oz wx wy wz info)", tok.size()));
      double v[14];
      for (int c = 0; c < 14; ++c) v[c] = parse_double(src, tok[c], "particle value");
      if (!(v[6] > 0.0)) src.fail(fmt::format("radius {} is not positive", v[6]));
      p.id.push_back(static_cast<std::int64_t>(k));
      p.position.emplace_back(v[0], v[1], v[2]);
      p.velocity.emplace_back(v[3], v[4], v[5]);
      p.radius.push_back(v[6]);
      p.angular_velocity.emplace_back(v[10], v[11], v[12]);
      p.mass.push_back(density_of(k) * 4.0 / 3.0 * M_PI * v[6] * v[6] * v[6]);
    }
    attach_contacts(s);
    ++rep.snapshots;
    return true;
  }
};

MercurySource::MercurySource(const std::string& data_path, const ReadOptions& options)
    : impl_(std::make_unique<Impl>(data_path, options)) {
  Impl& m = *impl_;
  m.rep.restart = sibling(data_path, ".restart");
  m.rep.fstat = options.contacts.empty() ? sibling(data_path, ".fstat") : options.contacts;
  if (!m.rep.restart.empty()) {
    m.restart = read_mercury_restart(m.rep.restart);
    m.have_restart = true;
  }
  if (!m.rep.fstat.empty()) m.fstat = std::make_unique<FstatReader>(m.rep.fstat);
}

MercurySource::~MercurySource() = default;

bool MercurySource::next(Snapshot& s) { return impl_->next(s); }

const MercuryReport& MercurySource::report() const { return impl_->rep; }

std::vector<Snapshot> read_mercury(const std::string& data_path, const ReadOptions& options, MercuryReport* report) {
  MercurySource source(data_path, options);
  std::vector<Snapshot> out;
  Snapshot s;
  while (source.next(s)) out.push_back(std::move(s));
  if (report) *report = source.report();
  return out;
}

}  // namespace mm::coarse::io
