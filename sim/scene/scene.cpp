#include "sim/scene/scene.hpp"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <limits>
#include <numbers>

#include "sim/contact/stability_limit.hpp"
#include "sim/scene/contact_section.hpp"
#include "sim/scene/toml_table.hpp"

namespace mm::sim {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();

ParticleSpec read_particles(const toml::value& v, const std::string& scene_dir) {
  TomlTable t(v, "[particles]");
  ParticleSpec s;
  s.density = t.number_in("density", 0.0, inf, std::nullopt, true);
  if (t.has("from")) {
    s.from = t.text("from");
    if (std::filesystem::path(s.from).is_relative()) s.from = scene_dir + "/" + s.from;
    std::error_code ec;  // a hostile name (too long, bad bytes) is "does not exist", not a throw
    if (!std::filesystem::is_regular_file(s.from, ec))
      t.fail("from", fmt::format("`from` file {} does not exist or is not a file", s.from));
    s.replicate = t.integer_in("replicate", 1, 464, 1);  // 464^3 copies of one particle: < 1e8
    t.reject_unknown_keys();
    return s;
  }
  if (t.has("replicate")) t.fail("replicate", "`replicate` copies a `from` state: it needs `from`");
  s.count = t.integer_in("count", 1, kMaxParticles);
  s.radius_min = t.number_in("radius_min", 0.0, inf, std::nullopt, true);
  s.radius_max = t.number_in("radius_max", 0.0, inf, std::nullopt, true);
  if (s.radius_max < s.radius_min) t.fail("radius_max", "`radius_max` must not be below `radius_min`");
  s.distribution = t.choice("distribution", {"uniform"}, "uniform");
  s.seed = static_cast<std::uint64_t>(t.integer_in("seed", 0, std::numeric_limits<long long>::max(), 1));
  s.initial_volume_fraction = t.number_in("initial_volume_fraction", 0.0, 0.5, std::nullopt, true);
  t.reject_unknown_keys();
  return s;
}

// "FILE:LINE" of a key, for the checks made after the table is read.
std::string location_of(const TomlTable& t, const std::string& key) {
  const toml::source_location at = t.raw().at(key).location();
  return fmt::format("{}:{}", at.file_name(), at.line());
}

IntegrationSpec read_integration(const toml::value& v) {
  TomlTable t(v, "[integration]");
  IntegrationSpec s;
  if (t.has("dt") == t.has("dt_over_tc"))
    t.fail("dt", "[integration] needs exactly one of `dt` and `dt_over_tc`");
  if (t.has("dt")) s.dt = t.number_in("dt", 0.0, inf, std::nullopt, true);
  else s.dt_over_tc = t.number_in("dt_over_tc", 0.0, 1.0, std::nullopt, true);
  s.skin = t.number_in("skin", 0.0, inf, kDefaultSkin, true);
  // Two levels unless asked otherwise: the same trajectory as one list of `skin`, fewer cell searches.
  s.candidate_skin = t.number_in("candidate_skin", 0.0, inf, s.skin + kCandidateSkinMargin, false);
  if (s.candidate_skin != 0.0 && !(s.candidate_skin > s.skin))
    t.fail("candidate_skin", fmt::format("[integration] candidate_skin = {} must be above skin = {} (or 0: one list)",
                                         s.candidate_skin, s.skin));
  s.force_dt = t.boolean("force_dt", false);
  s.sort_every = t.integer_in("sort_every", 0, std::numeric_limits<long long>::max(), 1000);
  s.sort_order = t.choice("sort_order", {"rows", "morton"}, "rows") == "morton" ? SortOrder::morton
                                                                          : SortOrder::cell_rows;
  s.dt_location = location_of(t, s.dt ? "dt" : "dt_over_tc");
  t.reject_unknown_keys();
  return s;
}

Phase read_phase(const toml::value& v, std::size_t index) {
  TomlTable t(v, fmt::format("[[protocol]] #{}", index + 1));
  Phase ph;
  const std::string kind = t.choice("kind", {"compress", "decompress", "relax"});
  ph.kind = kind == "compress" ? PhaseKind::compress
            : kind == "decompress" ? PhaseKind::decompress : PhaseKind::relax;
  if (t.has("duration")) ph.duration = t.number_in("duration", 0.0, inf, std::nullopt, true);
  for (const char* key : {"duration", "strain_rate", "steps"})
    if (t.has(key) && ph.length_location.empty()) ph.length_location = location_of(t, key);
  if (ph.kind == PhaseKind::relax) {
    if (t.has("until_kinetic_energy_below"))
      ph.until_kinetic_energy_below = t.number_in("until_kinetic_energy_below", 0.0, inf, std::nullopt, true);
    if (!ph.duration && !ph.until_kinetic_energy_below)
      t.fail("duration", "a relax phase needs `duration` and/or `until_kinetic_energy_below`");
    t.reject_unknown_keys();
    return ph;
  }
  if (t.has("box_strain_rate")) {  // LAMMPS-style: a fixed rate for a fixed number of steps
    ph.box_strain_rate = t.number("box_strain_rate");
    ph.steps = t.integer_in("steps", 1, static_cast<long long>(kMaxPhaseSteps));
    if ((ph.kind == PhaseKind::compress) != (*ph.box_strain_rate < 0))
      t.fail("box_strain_rate", "`box_strain_rate` must be < 0 to compress and > 0 to decompress");
    t.reject_unknown_keys();
    return ph;
  }
  ph.to = t.number_in("to", 0.0, 0.95, std::nullopt, true);
  if (t.has("strain_rate") == t.has("duration"))
    t.fail("to", "a compress/decompress phase needs exactly one of `duration` and `strain_rate`");
  if (t.has("strain_rate")) ph.strain_rate = t.number_in("strain_rate", 0.0, inf, std::nullopt, true);
  t.reject_unknown_keys();
  return ph;
}

OutputSpec read_output(const toml::value& v) {
  TomlTable t(v, "[output]");
  OutputSpec s;
  const long long big = std::numeric_limits<long long>::max();
  s.observables_every = t.integer_in("observables_every", 1, big, 1000);
  s.snapshots_every = t.integer_in("snapshots_every", 0, big, 0);
  s.contacts = t.boolean("contacts", true);
  s.velocities = t.boolean("velocities", true);
  s.checkpoint_every = t.integer_in("checkpoint_every", 0, big, 100000);
  s.energy_budget = t.boolean("energy_budget", true);
  t.reject_unknown_keys();
  return s;
}
}  // namespace

std::string Phase::name() const {
  switch (kind) {
    case PhaseKind::compress: return "compress";
    case PhaseKind::decompress: return "decompress";
    case PhaseKind::relax: return "relax";
  }
  return "?";
}

std::int64_t phase_steps(const Phase& phase, std::size_t index, const std::string& key, double duration,
                         double dt) {
  const double steps = std::round(duration / dt);
  if (std::isfinite(steps) && steps <= kMaxPhaseSteps) return static_cast<std::int64_t>(steps);
  throw SceneError(fmt::format(
      "{}[[protocol]] #{} ({}): `{}` gives a phase of {:.6g} time units, {:.6g} steps of dt = {:.6g}: "
      "more than the {:.0e} steps a phase may have",
      phase.length_location.empty() ? "" : phase.length_location + ": ",
      index + 1, phase.name(), key, duration, steps, dt, kMaxPhaseSteps));
}

double smallest_contact_time(const ContactParams& c, double radius_min, double density) {
  const double m = density * 4.0 / 3.0 * std::numbers::pi * std::pow(radius_min, 3);
  const double m_r = 0.5 * m;
  const double eta = c.gamma_n / (2.0 * m_r);
  const double w2 = c.k2hat() / m_r - eta * eta;
  // Overdamped: no oscillation; the elastic time scale bounds the step instead.
  return w2 > 0 ? std::numbers::pi / std::sqrt(w2) : std::numbers::pi / std::sqrt(c.k2hat() / m_r);
}

double checked_time_step(const Scene& scene, double radius_min, double density) {
  const IntegrationSpec& in = scene.integration;
  const double tc = smallest_contact_time(scene.contact, radius_min, density);
  const double dt = in.dt ? *in.dt : *in.dt_over_tc * tc;
  const TimeStepLimit limit = time_step_limit(scene.contact, radius_min, density);
  if (!(dt <= limit.dt_max) && !in.force_dt)
    throw SceneError(fmt::format(
        "{}: [integration] {} gives dt = {:.6g}, above the stability limit {:.6g} ({:.3g} of it; "
        "{}; t_c = {:.6g}); set `force_dt = true` in [integration] to run anyway",
        in.dt_location.empty() ? scene.path : in.dt_location, in.dt ? "`dt`" : "`dt_over_tc`", dt,
        limit.dt_max, dt / limit.dt_max, limit.describe(), tc));
  return dt;
}

Scene read_scene(const std::string& path) {
  const toml::value root = parse_toml_file(path);
  TomlTable top(root, fmt::format("scene file {}", path));
  Scene s;
  s.path = path;
  const std::string dir = std::filesystem::path(path).parent_path().string();
  s.particles = read_particles(top.value("particles"), dir.empty() ? "." : dir);
  s.contact = read_contact_section(top.value("contact"));
  s.integration = read_integration(top.value("integration"));
  const toml::value& protocol = top.value("protocol");
  if (!protocol.is_array() || protocol.as_array().empty())
    top.fail("protocol", "`protocol` must be a non-empty array of tables ([[protocol]])");
  for (std::size_t i = 0; i < protocol.as_array().size(); ++i)
    s.protocol.push_back(read_phase(protocol.as_array()[i], i));
  if (top.has("output")) s.output = read_output(top.value("output"));
  top.reject_unknown_keys();
  // Generated particles: the smallest radius is known now (a `from` file is checked by the runner).
  std::optional<double> dt = s.integration.dt;
  if (s.particles.from.empty()) dt = checked_time_step(s, s.particles.radius_min, s.particles.density);
  // A phase's duration gives its steps once dt is known; a strain rate's needs the state (the runner).
  if (dt)
    for (std::size_t i = 0; i < s.protocol.size(); ++i)
      if (s.protocol[i].duration) phase_steps(s.protocol[i], i, "duration", *s.protocol[i].duration, *dt);
  return s;
}

}  // namespace mm::sim
