#include "sim/engine/checkpoint.hpp"

#include <fmt/format.h>
#include <fstream>
#include <iterator>
#include <sstream>

#include "sim/engine/checkpoint_file.hpp"

namespace mm::sim {

namespace {

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot read (for the scene fingerprint)", path));
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

template <class T> std::string opt(const std::optional<T>& v) { return v ? fmt::format("{}", *v) : "-"; }

// Every value of a Scene built in code (no file): doubles in their shortest exact form.
std::string canonical_text(const Scene& s) {
  const ParticleSpec& p = s.particles;
  const ContactParams& c = s.contact;
  const IntegrationSpec& i = s.integration;
  const OutputSpec& o = s.output;
  std::string t = fmt::format(
      "particles {} {} {} {} {} {} {} from={} replicate={}\n", p.count, p.radius_min, p.radius_max,
      p.distribution, p.density, p.seed, p.initial_volume_fraction, p.from, p.replicate);
  t += fmt::format("contact {} {} {} {} {} {} {} {} {} {} {} {} {} {}\n", c.k, c.k1_over_k,
                   c.kc_over_k, c.phi_f, c.gamma_n, c.kt_over_k, c.mu_s, c.mu_d,
                   c.gammat_over_gamma, c.gammab_over_gamma, c.gammabr_over_gamma,
                   int(c.adhesive_update), int(c.coulomb_normal), int(c.tangential_arm));
  t += fmt::format("integration {} {} {} {} {} {} {}\n", opt(i.dt), opt(i.dt_over_tc), i.skin, i.candidate_skin,
                   i.force_dt, i.sort_every, int(i.sort_order));
  for (const Phase& ph : s.protocol)
    t += fmt::format("phase {} {} {} {} {} {} {}\n", ph.name(), opt(ph.to), opt(ph.duration),
                     opt(ph.strain_rate), opt(ph.until_kinetic_energy_below),
                     opt(ph.box_strain_rate), opt(ph.steps));
  t += fmt::format("output {} {} {} {} {} {}\n", o.observables_every, o.snapshots_every, o.contacts,
                   o.velocities, o.checkpoint_every, o.energy_budget);
  return t;
}

}  // namespace

std::uint64_t scene_fingerprint(const Scene& scene) {
  std::error_code ec;
  const std::string text = std::filesystem::is_regular_file(scene.path, ec) ? "file\n" + file_bytes(scene.path)
                                                                          : "values\n" + canonical_text(scene);
  std::uint64_t h = fnv1a64(text.data(), text.size());
  if (!scene.particles.from.empty()) {
    const std::string from = file_bytes(scene.particles.from);
    h = fnv1a64(from.data(), from.size(), h);
  }
  return h;
}

// The one place that sees (and restores) the private state of System and NeighborList.
class CheckpointAccess {
 public:
  static void save(CheckpointWriter& w, const System& s) {
    const Particles& p = s.particles();  // full-step velocities, as checkpoints have always held
    w.put("system.step", s.step_);
    w.put("system.time", s.time_);
    w.put("system.dt", s.dt_);
    w.put("system.box_length", s.box_.length);
    w.put("system.strain_rate", s.strain_rate_);
    w.put("system.particle_volume", s.particle_volume_);
    w.put("system.deformation_work", s.deformation_work_);
    w.put("system.dissipated_energy", s.dissipated_energy_);
    w.put("system.viscous_virial", s.sums_.viscous_virial);
    w.put("system.virial", std::vector<double>(s.sums_.virial.data(), s.sums_.virial.data() + 9));
    w.put("system.contacts", static_cast<std::uint64_t>(s.sums_.contacts));
    w.put("system.elastic_energy", s.sums_.elastic_energy);
    w.put("system.contact_counts", s.counts_);
    w.put("particles.count", static_cast<std::uint64_t>(p.size()));
    w.put("particles.id", p.id);
    w.put("particles.home", p.home);
    w.put("system.last_sort_step", s.last_sort_step_);
    w.put("system.sorts", s.sorts_);
    w.put("system.border_packed", static_cast<std::uint8_t>(s.border_packed_));
    for (const auto& [name, v] : Particles::double_arrays(p)) w.put("particles." + name, *v);
    const NeighborList& l = s.list_;
    w.put("list.skin", l.skin_);
    w.put("list.with_spring", static_cast<std::uint8_t>(l.with_spring_));
    w.put("list.builds", static_cast<std::uint64_t>(l.builds_));
    w.put("list.length_at_build", l.length_at_build_);
    w.put("list.max_radius", l.max_radius_);
    w.put("list.x_ref", l.x_ref_);
    w.put("list.y_ref", l.y_ref_);
    w.put("list.z_ref", l.z_ref_);
    w.put("list.start", l.start);
    w.put("list.j", l.j);
    w.put("list.delta_max", l.delta_max);
    w.put("list.xi_x", l.xi_x);
    w.put("list.xi_y", l.xi_y);
    w.put("list.xi_z", l.xi_z);
    w.put("list.sliding", l.sliding);
  }

  static void load(const CheckpointReader& r, const Scene& scene, System& s) {
    const std::size_t n = r.scalar<std::uint64_t>("particles.count");
    if (n != s.p_.size())
      r.fail(fmt::format("checkpoint has {} particles, the scene {}", n, s.p_.size()));
    if (r.scalar<double>("system.dt") != s.dt_)
      r.fail(fmt::format("checkpoint has dt = {}, the scene {}", r.scalar<double>("system.dt"), s.dt_));
    const bool rotation = scene.contact.frictional();
    const std::size_t nr = rotation ? n : 0;
    Particles& p = s.p_;
    p.id = r.array<std::int64_t>("particles.id", n);
    // Checkpoints from before the spatial sorting hold the input order.
    if (r.has("particles.home")) {
      p.home = r.array<std::uint32_t>("particles.home", n);
      std::vector<bool> seen(n, false);
      for (std::uint32_t h : p.home) {
        if (h >= n || seen[h]) r.fail("corrupt checkpoint (`particles.home` is not a permutation)");
        seen[h] = true;
      }
      s.last_sort_step_ = r.scalar<std::int64_t>("system.last_sort_step");
      s.sorts_ = r.scalar<std::int64_t>("system.sorts");
    } else {
      p.set_input_order();
    }
    for (const auto& [name, v] : Particles::double_arrays(p))
      *v = r.array<double>("particles." + name, is_rotation_array(name) ? nr : n);
    s.box_.length = r.scalar<double>("system.box_length");
    s.step_ = r.scalar<std::int64_t>("system.step");
    s.kick_pending_ = false;  // the checkpoint holds the full-step velocities
    // Whether the numbering packs the threads' border (an extra renumbering otherwise comes at
    // the next rebuild); checkpoints from before it was saved: as their build did, no extra one.
    s.border_packed_ = !r.has("system.border_packed") || r.scalar<std::uint8_t>("system.border_packed") != 0;
    s.time_ = r.scalar<double>("system.time");
    s.strain_rate_ = r.scalar<double>("system.strain_rate");
    s.particle_volume_ = r.scalar<double>("system.particle_volume");
    s.deformation_work_ = r.scalar<double>("system.deformation_work");
    s.dissipated_energy_ = r.scalar<double>("system.dissipated_energy");
    s.sums_.viscous_virial = r.scalar<double>("system.viscous_virial");
    const std::vector<double> virial = r.array<double>("system.virial", 9);
    std::copy(virial.begin(), virial.end(), s.sums_.virial.data());
    s.sums_.contacts = r.scalar<std::uint64_t>("system.contacts");
    s.sums_.elastic_energy = r.scalar<double>("system.elastic_energy");
    s.counts_ = r.array<std::uint32_t>("system.contact_counts");
    if (!s.counts_.empty() && s.counts_.size() != n) r.fail("checkpoint field `system.contact_counts` does not match the particle count");

    NeighborList& l = s.list_;
    const double saved_skin = r.scalar<double>("list.skin");
    const bool saved_spring = r.scalar<std::uint8_t>("list.with_spring") != 0;
    if (saved_skin != scene.integration.skin || saved_spring != rotation)
      r.fail(fmt::format(
          "the checkpoint's neighbour list (skin {}, {}) does not match the scene (skin {}, {}); a scene "
          "without `skin` took 0.3 before the two-level list became the default and takes 0.1 now: resume "
          "with the program that started the run, or start afresh",
          saved_skin, saved_spring ? "friction" : "no friction", scene.integration.skin,
          rotation ? "friction" : "no friction"));
    l.builds_ = r.scalar<std::uint64_t>("list.builds");
    l.candidates_valid_ = false;  // built for the state the System started from, not this one
    l.length_at_build_ = r.scalar<double>("list.length_at_build");
    l.max_radius_ = r.scalar<double>("list.max_radius");
    l.x_ref_ = r.array<double>("list.x_ref", n);
    l.y_ref_ = r.array<double>("list.y_ref", n);
    l.z_ref_ = r.array<double>("list.z_ref", n);
    l.start = r.array<std::uint32_t>("list.start", n + 1);
    l.j = r.array<std::uint32_t>("list.j");
    const std::size_t m = l.j.size(), mr = rotation ? m : 0;
    l.delta_max = r.array<double>("list.delta_max", m);
    l.xi_x = r.array<double>("list.xi_x", mr);
    l.xi_y = r.array<double>("list.xi_y", mr);
    l.xi_z = r.array<double>("list.xi_z", mr);
    l.sliding = r.array<std::uint8_t>("list.sliding", mr);
    // The force loop indexes with these: a list that is not a valid half list is refused.
    bool valid = l.start[0] == 0 && l.start[n] == m;
    for (std::size_t i = 0; valid && i < n; ++i) {
      valid = l.start[i] <= l.start[i + 1] && l.start[i + 1] <= m;
      for (std::uint32_t k = l.start[i]; valid && k < l.start[i + 1]; ++k)
        valid = l.j[k] > i && l.j[k] < n && (k == l.start[i] || l.j[k] > l.j[k - 1]);
    }
    if (!valid) r.fail("corrupt checkpoint (the neighbour list is not a sorted half list)");
    l.mark_changed();
  }

 private:
  static bool is_rotation_array(const std::string& name) {
    return name[0] == 'w' || name[0] == 't' || name == "inv_inertia";
  }
};

std::size_t write_checkpoint(const std::filesystem::path& file, const System& system,
                             const RunCheckpoint& run) {
  CheckpointWriter w(file);
  w.put("scene.fingerprint", run.scene_fingerprint);
  w.put("run.phase", run.position.phase);
  w.put("run.k", run.position.k);
  w.put("run.plan_steps", run.position.plan_steps);
  w.put("run.plan_strain_rate", run.position.plan_strain_rate);
  w.put("run.initial_mechanical_energy", run.initial_mechanical_energy);
  w.put("run.threads", static_cast<std::int64_t>(run.threads));
  w.put("output.csv_bytes", run.output.csv_bytes);
  w.put("output.csv_last_step", run.output.csv_last_step);
  w.put("output.csv_rows", run.output.csv_rows);
  w.put("output.frames", run.output.frames);
  w.put("output.last_frame_step", run.output.last_frame_step);
  CheckpointAccess::save(w, system);
  w.commit();
  return w.payload_bytes() + 32;
}

void restore_checkpoint(const std::filesystem::path& file, const Scene& scene, System& system,
                        RunCheckpoint& run) {
  const CheckpointReader r(file);
  run.scene_fingerprint = r.scalar<std::uint64_t>("scene.fingerprint");
  const std::uint64_t want = scene_fingerprint(scene);
  if (run.scene_fingerprint != want)
    r.fail(fmt::format("checkpoint of another scene (its fingerprint {:016x}, {} has {:016x}): "
                       "resume with the scene that started this run, or start afresh in another --out",
                       run.scene_fingerprint, scene.path, want));
  run.position.phase = r.scalar<std::uint64_t>("run.phase");
  run.position.k = r.scalar<std::int64_t>("run.k");
  run.position.plan_steps = r.scalar<std::int64_t>("run.plan_steps");
  run.position.plan_strain_rate = r.scalar<double>("run.plan_strain_rate");
  run.initial_mechanical_energy = r.scalar<double>("run.initial_mechanical_energy");
  run.threads = static_cast<std::int32_t>(r.scalar<std::int64_t>("run.threads"));
  if (run.position.phase > scene.protocol.size() || run.position.k < 1)
    r.fail(fmt::format("checkpoint stands at phase {} step {}, outside the scene's {} phases",
                       run.position.phase, run.position.k, scene.protocol.size()));
  run.output.csv_bytes = r.scalar<std::uint64_t>("output.csv_bytes");
  run.output.csv_last_step = r.scalar<std::int64_t>("output.csv_last_step");
  run.output.csv_rows = r.scalar<std::uint64_t>("output.csv_rows");
  run.output.frames = r.scalar<std::uint64_t>("output.frames");
  run.output.last_frame_step = r.scalar<std::int64_t>("output.last_frame_step");
  CheckpointAccess::load(r, scene, system);
}

}  // namespace mm::sim
