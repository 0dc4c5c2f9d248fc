#pragma once
// A scene file (TOML): what to simulate and how. Every key is documented in docs/scene-format.md.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sim/contact/contact_params.hpp"
#include "sim/engine/sort_order.hpp"

namespace mm::sim {

// The most particles a scene may make, by `count` or by `replicate`: more is a typo, which would
// end in a bare std::bad_alloc rather than a message naming the key.
inline constexpr std::int64_t kMaxParticles = 100000000;

struct ParticleSpec {
  std::int64_t count = 0;
  double radius_min = 0.5, radius_max = 1.5;
  std::string distribution = "uniform";  // radii uniform in [min, max]
  double density = 2000.0;
  std::uint64_t seed = 1;
  double initial_volume_fraction = 0.3;
  std::string from;  // LAMMPS data file (atom_style sphere) to start from, instead of generating
  // Copies of the `from` state per box edge: the box grows n times and holds n^3 copies of it
  // (as LAMMPS `replicate n n n`). Makes a large dense packing from a small one in seconds.
  std::int64_t replicate = 1;
};

enum class PhaseKind { compress, decompress, relax };

struct Phase {
  PhaseKind kind = PhaseKind::relax;
  std::optional<double> to;             // target volume fraction (compress/decompress)
  std::optional<double> duration;       // time units
  std::optional<double> strain_rate;    // |d ln L / dt| per axis (true strain rate)
  std::optional<double> until_kinetic_energy_below;  // relax: stop early
  std::optional<double> box_strain_rate;             // raw d ln L/dt, no target (LAMMPS deform trate)
  std::optional<std::int64_t> steps;                 // with box_strain_rate: fixed step count
  std::string length_location;  // "FILE:LINE" of the key that sets its length, for messages
  std::string name() const;
};

// More steps than this in one phase is a typo (1e15 steps of a microsecond each: 30 years), not
// a run: refused, as a count past the step counter's range silently became 0 or 1 steps.
inline constexpr double kMaxPhaseSteps = 1e15;

// The whole steps of `duration` at `dt` in phase `index` (0-based) of a protocol, the duration
// given by (or derived from) `key`. Throws SceneError naming the key's line, the phase and dt
// when the count is not finite or above kMaxPhaseSteps.
std::int64_t phase_steps(const Phase& phase, std::size_t index, const std::string& key, double duration,
                         double dt);

// A scene's skin, and its candidate skin this much beyond it, unless it gives them (a two-level list).
inline constexpr double kDefaultSkin = 0.1, kCandidateSkinMargin = 0.4;

struct IntegrationSpec {
  std::optional<double> dt;
  std::optional<double> dt_over_tc;  // fraction of the smallest pair's contact duration
  double skin = kDefaultSkin;        // Verlet skin (length units) of the force loop's list
  // > skin: the list is filtered from a candidate list of this skin, searched in the cells only
  // when the particles have moved too far for it (NeighborList::configure); 0: one level.
  double candidate_skin = kDefaultSkin + kCandidateSkinMargin;
  bool force_dt = false;             // accept a dt above the stability limit
  std::int64_t sort_every = 1000;    // renumber particles in space every this many steps (0: never)
  SortOrder sort_order = SortOrder::cell_rows;  // `sort_order` "rows" or "morton" (sort_order.hpp)
  std::string dt_location;           // "FILE:LINE" of the dt (or dt_over_tc) key, for messages
};

struct OutputSpec {
  std::int64_t observables_every = 1000;  // steps
  std::int64_t snapshots_every = 0;       // steps; 0: first and last only
  bool contacts = true;                   // per-contact data in snapshots
  bool velocities = true;
  std::int64_t checkpoint_every = 100000; // steps; 0: only at phase ends and on SIGINT/SIGTERM
  bool energy_budget = true;  // count the dissipation term by term (e_dissipated_sum, e_budget_error)
};

struct Scene {
  std::string path;
  ParticleSpec particles;
  ContactParams contact;
  IntegrationSpec integration;
  std::vector<Phase> protocol;
  OutputSpec output;
};

// Reads and checks a scene file; every error names the file, the line and the key.
Scene read_scene(const std::string& path);

// Contact duration of the linear visco-elastic contact between the two smallest particles.
double smallest_contact_time(const ContactParams& c, double radius_min, double density);

// The time step the scene asks for, for these smallest particles. Throws SceneError naming the
// dt key's FILE:LINE and the limit when it exceeds the stability limit (sim/contact/
// stability_limit.hpp), unless `force_dt`. read_scene calls it for generated particles; the
// runner calls it again once a `from` file has given the radii.
double checked_time_step(const Scene& scene, double radius_min, double density);

}  // namespace mm::sim
