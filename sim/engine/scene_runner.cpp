#include "sim/engine/scene_runner.hpp"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <fcntl.h>
#include <numbers>
#include <optional>
#include <omp.h>
#include <stdexcept>
#include <unistd.h>

#include "coarse/io/h5md_writer.hpp"
#include "coarse/io/output_path.hpp"
#include "sim/engine/checkpoint.hpp"
#include "sim/engine/initial_packing.hpp"
#include "sim/engine/observables.hpp"
#include "sim/engine/system.hpp"
#include "sim/io/snapshot_export.hpp"

namespace mm::sim {

namespace {

using Clock = std::chrono::steady_clock;

// particle-steps in a run of plain steps (System::steps): ~0.1 s at ~50 ns a particle-step
constexpr std::int64_t kRunParticleSteps = 2'000'000;

// SIGINT/SIGTERM ask the run to stop after the current step; the run then writes what it has.
volatile std::sig_atomic_t stop_requested = 0;
extern "C" void request_stop(int) { stop_requested = 1; }

struct StopSignals {
  using Handler = void (*)(int);
  Handler old_int, old_term;
  StopSignals() {
    stop_requested = 0;
    old_int = std::signal(SIGINT, request_stop);
    old_term = std::signal(SIGTERM, request_stop);
  }
  ~StopSignals() {
    std::signal(SIGINT, old_int);
    std::signal(SIGTERM, old_term);
  }
};

struct PhasePlan {
  std::int64_t steps = 0;
  double strain_rate = 0.0;  // d ln L / dt
};

// Phase `index`'s steps and rate from volume fraction nu0. `predict`: a plan made before the run
// (check_phase_lengths), from a predicted nu0 that may sit at the target: no direction check.
PhasePlan plan_phase(const Phase& ph, std::size_t index, double nu0, double dt, bool predict = false) {
  PhasePlan plan;
  if (ph.kind == PhaseKind::relax) {
    plan.steps = ph.duration ? phase_steps(ph, index, "duration", *ph.duration, dt) : INT64_MAX;
    return plan;
  }
  if (ph.box_strain_rate) {
    plan.steps = *ph.steps;
    plan.strain_rate = *ph.box_strain_rate;
    return plan;
  }
  const double nu1 = *ph.to;
  const double log_ratio = std::log(nu0 / nu1) / 3.0;  // ln(L1/L0)
  if (!predict && ((ph.kind == PhaseKind::compress && !(nu1 > nu0)) ||
                   (ph.kind == PhaseKind::decompress && !(nu1 < nu0))))
    throw std::runtime_error(fmt::format("phase `{}` to nu = {} starts at nu = {:.6f}: wrong direction",
                                         ph.name(), nu1, nu0));
  const double duration = ph.duration ? *ph.duration : std::abs(log_ratio) / *ph.strain_rate;
  plan.steps = std::max<std::int64_t>(1, phase_steps(ph, index, ph.duration ? "duration" : "strain_rate",
                                                     duration, dt));
  // the rate that reaches the target exactly after a whole number of steps
  plan.strain_rate = log_ratio / (static_cast<double>(plan.steps) * dt);
  return plan;
}

// Plans every phase from the volume fraction the ones before it reach, before anything is
// written: a phase of too many steps (a strain rate's, known only from the state) is refused now,
// and so is a first phase in the wrong direction (its nu is the state's, not a prediction).
void check_phase_lengths(const Scene& scene, double nu, double dt) {
  for (std::size_t i = 0; i < scene.protocol.size(); ++i) {
    const PhasePlan plan = plan_phase(scene.protocol[i], i, nu, dt, /*predict=*/i > 0);
    nu *= std::exp(-3.0 * plan.strain_rate * static_cast<double>(plan.steps) * dt);  // nu ~ L^-3
  }
}

class ObservablesCsv {
 public:
  explicit ObservablesCsv(const std::string& path) : path_(path), out_(path) {
    if (!out_) throw std::runtime_error(fmt::format("{}: cannot write", path));
  }
  // Continues the file cut back to what it held at a checkpoint (at.csv_bytes long), after
  // checking that its row there is the checkpoint's last (at.csv_last_step).
  static ObservablesCsv resume(const std::string& path, const OutputPosition& at) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const auto size = fs::file_size(path, ec);
    if (ec || size < at.csv_bytes || at.csv_bytes == 0)
      throw std::runtime_error(fmt::format("{}: {} bytes, but the checkpoint was written when it had "
                                           "{}: not this run's file", path, ec ? 0 : size, at.csv_bytes));
    std::ifstream in(path, std::ios::binary);
    const std::uint64_t tail = std::min<std::uint64_t>(at.csv_bytes, 1 << 16);
    std::string last(tail, '\0');
    in.seekg(static_cast<std::streamoff>(at.csv_bytes - tail));
    in.read(last.data(), static_cast<std::streamsize>(tail));
    const std::string want = fmt::format("{},", at.csv_last_step);
    const std::size_t line = last.size() >= 2 ? last.rfind('\n', last.size() - 2) : std::string::npos;
    if (!in || last.back() != '\n' || last.compare(line == std::string::npos ? 0 : line + 1, want.size(), want) != 0)
      throw std::runtime_error(fmt::format("{}: the row at the checkpoint's length is not step {}: "
                                           "not this run's file", path, at.csv_last_step));
    in.close();
    fs::resize_file(path, at.csv_bytes);
    ObservablesCsv csv(path, std::ios::in | std::ios::out | std::ios::binary);
    csv.out_.seekp(0, std::ios::end);
    csv.header_ = true;
    csv.rows_ = at.csv_rows;
    csv.last_step_ = at.csv_last_step;
    return csv;
  }
  void write(const System& s, std::size_t phase, const std::string& kind,
             const std::vector<std::pair<std::string, double>>& cols) {
    if (!header_) {
      out_ << "step,time,phase,phase_kind";
      for (const auto& c : cols) out_ << ',' << c.first;
      out_ << '\n';
      header_ = true;
    }
    out_ << s.step_count() << ',' << fmt::format("{:.10g}", s.time()) << ',' << phase << ',' << kind;
    for (const auto& c : cols) out_ << ',' << fmt::format("{:.12g}", c.second);
    out_ << '\n';
    out_.flush();
    if (!out_) throw std::runtime_error(fmt::format("{}: write failed", path_));
    ++rows_;
    last_step_ = s.step_count();
  }
  // Where the file stands (everything written is flushed).
  OutputPosition position() {
    OutputPosition at;
    at.csv_bytes = static_cast<std::uint64_t>(out_.tellp());
    at.csv_rows = rows_;
    at.csv_last_step = last_step_;
    return at;
  }
 private:
  ObservablesCsv(const std::string& path, std::ios::openmode mode) : path_(path), out_(path, mode) {
    if (!out_) throw std::runtime_error(fmt::format("{}: cannot write", path));
  }
  std::string path_;
  std::ofstream out_;
  bool header_ = false;
  std::uint64_t rows_ = 0;
  std::int64_t last_step_ = -1;
};

// Data written with write() is safe from a killed process; fsync makes it safe from a crash of
// the machine too, so a checkpoint never refers to output that could be lost.
void sync_file(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    if (fd >= 0) ::close(fd);
    throw std::runtime_error(fmt::format("{}: cannot fsync before the checkpoint", path.string()));
  }
  ::close(fd);
}

class Progress {
 public:
  explicit Progress(bool on) : on_(on), tty_(isatty(STDERR_FILENO)), start_(Clock::now()), last_(start_) {}
  void update(const System& s, const std::string& phase, std::int64_t done, std::int64_t total,
              std::optional<double> p_star, std::int64_t steps_since_start) {
    if (!on_) return;
    const auto now = Clock::now();
    const double since_last = std::chrono::duration<double>(now - last_).count();
    if (since_last < (tty_ ? 0.5 : 10.0)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = steps_since_start / std::max(elapsed, 1e-9);
    const double left = total > 0 && total < INT64_MAX ? (total - done) / std::max(rate, 1e-9) : 0.0;
    const int width = 24;
    const int filled = total > 0 && total < INT64_MAX ? static_cast<int>(width * done / total) : 0;
    // P* is the last observables row's: "-" before the run has written one
    const std::string pressure = p_star ? fmt::format("{:.3e}", *p_star) : std::string("-");
    std::fprintf(stderr, "%s[%s%s] %-10s nu %.4f  P* %s  %.0f steps/s  phase left %.0f s%s",
                 tty_ ? "\r" : "", std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), phase.c_str(), s.volume_fraction(),
                 pressure.c_str(), rate, left, tty_ ? "   " : "\n");
    std::fflush(stderr);
  }
  void finish() {
    if (on_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  bool on_, tty_;
  Clock::time_point start_, last_;
};

}  // namespace

double scene_time_step(const Scene& scene, double radius_min, double density) {
  return checked_time_step(scene, radius_min, density);  // sim/scene/scene.cpp
}

RunSummary run_scene(const Scene& scene, const RunOptions& options) {
  namespace fs = std::filesystem;
  const fs::path dir(options.out_dir);
  const fs::path csv_path = dir / "observables.csv", h5_path = dir / "trajectory.h5";
  const fs::path checkpoint_path = dir / "checkpoint.mmck";
  // From the start: a signal while setting up stops the run after its first step, checkpointed.
  const StopSignals signals;
  if (options.resume) {
    if (options.overwrite)
      throw std::runtime_error("--resume and --overwrite together: resume continues the run in --out, "
                               "--overwrite starts it afresh; choose one");
    if (!fs::exists(checkpoint_path))
      throw std::runtime_error(fmt::format("{}: no checkpoint to resume from", checkpoint_path.string()));
    for (const fs::path& f : {csv_path, h5_path})
      if (!fs::exists(f))
        throw std::runtime_error(fmt::format("{} is missing: cannot resume the run in {}", f.string(),
                                             dir.string()));
  }
  // The scene may start from the earlier run's own trajectory: --overwrite would replace the
  // file the new run reads (every other subcommand refuses an --out that is its input, too).
  if (options.overwrite && !scene.particles.from.empty())
    for (const fs::path& f : {csv_path, h5_path, checkpoint_path})
      if (coarse::io::same_file(scene.particles.from, f.string()))
        throw std::runtime_error(fmt::format(
            "{}: the scene's `from` file {} is the earlier run's {}, which --overwrite would replace: "
            "copy it elsewhere first, or give another --out", scene.path, scene.particles.from, f.string()));
  fs::create_directories(dir);
  if (!options.overwrite && !options.resume)
    for (const fs::path& f : {csv_path, h5_path, checkpoint_path})
      if (fs::exists(f))
        throw std::runtime_error(fmt::format("{} exists: refusing to overwrite an earlier run "
                                             "(use --overwrite, --resume, or another --out)", f.string()));

  const bool rotation = scene.contact.frictional();
  InitialState init = scene.particles.from.empty()
                          ? random_packing(scene.particles, rotation)
                          : read_initial_state(scene.particles.from, rotation);
  if (scene.particles.replicate > 1) init = replicate(init, scene.particles.replicate);
  double radius_min = init.particles.radius.empty() ? 1.0 : init.particles.radius[0];
  double density = 0.0;
  for (std::size_t i = 0; i < init.particles.size(); ++i) {
    radius_min = std::min(radius_min, init.particles.radius[i]);
    density = init.particles.mass[i] / (4.0 / 3.0 * std::numbers::pi * std::pow(init.particles.radius[i], 3));
  }
  const double dt = scene_time_step(scene, radius_min, density);
  System system(std::move(init.particles), init.box_length, scene.contact, dt, scene.integration.skin,
                scene.integration.sort_every, scene.integration.candidate_skin, scene.integration.sort_order);
  check_phase_lengths(scene, system.volume_fraction(), dt);
  system.set_energy_budget(scene.output.energy_budget);
  system.set_adaptive_threads(!options.repeatable);
  RunCheckpoint checkpoint;
  checkpoint.scene_fingerprint = scene_fingerprint(scene);
  checkpoint.threads = omp_get_max_threads();
  RunSummary summary;
  if (options.resume) {
    restore_checkpoint(checkpoint_path, scene, system, checkpoint);
    summary.resumed_from_step = system.step_count();
    if (checkpoint.threads != omp_get_max_threads())
      std::fprintf(stderr, "note: %s was written by a run with %d OpenMP threads, this one has %d: "
                   "the trajectory is the same bit for bit; pressure and energy sums, added per "
                   "thread, differ at round-off (set OMP_NUM_THREADS=%d and --repeatable for those too)\n",
                   checkpoint_path.c_str(), checkpoint.threads, omp_get_max_threads(), checkpoint.threads);
  }

  // An earlier run's files go only now, when the new one has read its state and planned its
  // phases (check_phase_lengths): a scene that fails before (a bad `from`, a first phase in the
  // wrong direction) leaves them as they were.
  if (options.overwrite) fs::remove(checkpoint_path);  // never resume into a stale checkpoint
  coarse::H5mdWriterOptions wopt;
  wopt.overwrite = options.overwrite;
  wopt.write_velocity = scene.output.velocities;
  wopt.write_angular_velocity = scene.output.velocities && rotation;
  wopt.write_contacts = scene.output.contacts;
  coarse::H5mdWriter trajectory = options.resume
                                      ? coarse::H5mdWriter::resume(h5_path.string(), system.step_count(), wopt)
                                      : coarse::H5mdWriter(h5_path.string(), wopt);
  if (options.resume && trajectory.frames_written() != checkpoint.output.frames)
    throw std::runtime_error(fmt::format(
        "{}: {} frames up to step {}, but the checkpoint was written after frame {} (step {}): not "
        "this run's trajectory, or frames flushed before the checkpoint were lost", h5_path.string(),
        trajectory.frames_written(), system.step_count(), checkpoint.output.frames,
        checkpoint.output.last_frame_step));
  ObservablesCsv csv = options.resume ? ObservablesCsv::resume(csv_path.string(), checkpoint.output)
                                      : ObservablesCsv(csv_path.string());
  Progress progress(options.progress);

  // Every measured step gives the contacts' pairs (for the coordination measures); the full
  // records only a step whose snapshot writes the contacts (96 bytes a contact: ~400 MB at 1e6).
  ContactPairs pairs;
  std::vector<ContactRecord> records;
  auto measured_step = [&](bool for_snapshot) {
    system.step(true, for_snapshot && scene.output.contacts ? &records : nullptr, &pairs);
  };
  std::int64_t last_frame_step = checkpoint.output.last_frame_step;
  auto write_snapshot = [&] {
    trajectory.append(export_snapshot(system, scene.output.contacts ? &records : nullptr,
                                      scene.output.velocities));
    trajectory.flush();
    last_frame_step = system.step_count();
  };
  double e0 = checkpoint.initial_mechanical_energy;
  auto write_observables = [&](std::size_t phase, const std::string& kind) {
    const Observables o = measure_observables(system, &pairs);
    const auto cols = observable_columns(o, e0);
    csv.write(system, phase, kind, cols);
    auto series = cols;
    series.emplace_back("phase", static_cast<double>(phase));
    trajectory.append_observables(system.step_count(), system.time(), series);
    return o;
  };
  // Outputs first (flushed, fsynced), then the checkpoint that refers to them.
  auto write_checkpoint_at = [&](const ProtocolPosition& next) {
    const auto t0 = Clock::now();
    trajectory.flush();
    sync_file(csv_path);
    sync_file(h5_path);
    checkpoint.position = next;
    checkpoint.output = csv.position();
    checkpoint.output.frames = trajectory.frames_written();
    checkpoint.output.last_frame_step = last_frame_step;
    summary.checkpoint_bytes = write_checkpoint(checkpoint_path, system, checkpoint);
    ++summary.checkpoints;
    summary.checkpoint_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  };
  ProtocolPosition at;
  if (options.resume) {
    at = checkpoint.position;
  } else {
    // The initial state: one measured evaluation with records.
    const Observables first = measure_observables(system);
    e0 = checkpoint.initial_mechanical_energy = first.e_kin + first.e_rot + first.e_elastic;
    measured_step(true);
    write_observables(0, scene.protocol.front().name());
    write_snapshot();
    write_checkpoint_at(at);
  }

  bool interrupted = false;
  const auto start = Clock::now();
  std::int64_t steps_done = 0;
  const std::int64_t obs_every = scene.output.observables_every;
  const std::int64_t snap_every = scene.output.snapshots_every;
  const std::int64_t checkpoint_every = scene.output.checkpoint_every;
  // Runs of plain steps (System::steps) last ~0.1 s at most, so that the progress line and a
  // stop request (SIGINT, SIGTERM) are seen as often as before.
  const std::int64_t max_run =
      std::clamp<std::int64_t>(kRunParticleSteps / std::max<std::int64_t>(1, static_cast<std::int64_t>(system.particle_count())), 1, 1000);
  // What the output's intervals ask of step g (1-based, over the whole run); the phase's last
  // step and the run's measure and write as well.
  const auto periodic_snapshot = [&](std::int64_t g) { return snap_every > 0 && g % snap_every == 0; };
  const auto periodic_observables = [&](std::int64_t g) { return g % obs_every == 0; };
  const auto checkpoint_after = [&](std::int64_t g) { return checkpoint_every > 0 && g % checkpoint_every == 0; };
  std::optional<double> p_star;  // of the last observables row, for the progress line
  for (std::size_t ph = at.phase; ph < scene.protocol.size() && !interrupted; ++ph) {
    const Phase& phase = scene.protocol[ph];
    // A phase under way goes on with its plan; a new one plans from the state, as in a fresh run.
    const bool under_way = ph == at.phase && at.k > 1;
    PhasePlan plan;
    if (under_way) plan = {at.plan_steps, at.plan_strain_rate};
    else plan = plan_phase(phase, ph, system.volume_fraction(), system.dt());
    system.set_strain_rate(plan.strain_rate);
    const std::string kind = phase.name();
    const auto phase_start = Clock::now();
    const std::int64_t phase_steps_before = steps_done;
    const std::size_t phase_builds_before = system.neighbor_list().builds();
    for (std::int64_t k = under_way ? at.k : 1; k <= plan.steps; ++k) {
      std::int64_t global = system.step_count() + 1;
      const bool last = k == plan.steps;
      const bool snap = periodic_snapshot(global) || (last && ph + 1 == scene.protocol.size());
      const bool obs = periodic_observables(global) || last || snap;
      if (obs) {
        measured_step(snap);  // pairs at every row: rattler-corrected C
        ++steps_done;
      } else {
        // This step and the plain ones after it in one call (on threads, one parallel region):
        // up to a step that measures (not in the run) or one after which the loop may write a
        // checkpoint or stop (the run's last), the phase's last step excluded.
        const auto measures = [&](std::int64_t g) { return periodic_snapshot(g) || periodic_observables(g); };
        const auto ends_run = [&](std::int64_t g) { return checkpoint_after(g) || g == options.stop_at_step; };
        std::int64_t run = 1;
        while (run < max_run && !ends_run(global + run - 1) && k + run < plan.steps && !measures(global + run)) ++run;
        system.steps(run);
        steps_done += run;
        k += run - 1;
        global += run - 1;
      }
      if (obs) {
        const Observables o = write_observables(ph, kind);
        p_star = o.p_star;
        if (phase.until_kinetic_energy_below && o.e_kin + o.e_rot < *phase.until_kinetic_energy_below) {
          // Relaxed early. The end of the run (or of a phase, when snapshots are periodic) gets a
          // snapshot with contacts: one more measured step if this one carried no records.
          if (snap_every > 0 || ph + 1 == scene.protocol.size()) {
            if (!snap) {
              measured_step(true);
              ++steps_done;
              write_observables(ph, kind);
            }
            write_snapshot();
          }
          break;
        }
      }
      if (snap) write_snapshot();
      const ProtocolPosition next =
          last ? ProtocolPosition{ph + 1, 1, 0, 0.0} : ProtocolPosition{ph, k + 1, plan.steps, plan.strain_rate};
      if (checkpoint_after(global) && !last) write_checkpoint_at(next);
      progress.update(system, kind, k, plan.steps, p_star, steps_done);
      if (stop_requested || global == options.stop_at_step) {
        interrupted = true;
        // The checkpoint is the state after this step; the final snapshot below (one more
        // measured step) is for the reader of an interrupted run, and a resume drops it.
        write_checkpoint_at(next);
        if (!snap) {  // the state at the stop, complete with contacts
          measured_step(true);
          ++steps_done;
          write_observables(ph, kind);
          write_snapshot();
        }
        break;
      }
    }
    summary.phases.push_back({ph, kind, steps_done - phase_steps_before,
                              std::chrono::duration<double>(Clock::now() - phase_start).count(),
                              system.neighbor_list().builds() - phase_builds_before});
    if (!interrupted) write_checkpoint_at({ph + 1, 1, 0, 0.0});
  }
  system.set_strain_rate(0.0);
  progress.finish();
  trajectory.close();
  summary.steps = steps_done;
  summary.final_step = system.step_count();
  summary.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  summary.final_volume_fraction = system.volume_fraction();
  summary.neighbor_builds = system.neighbor_list().builds();
  summary.spatial_sorts = system.spatial_sorts();
  const ThreadChoice& choice = system.thread_choice();
  summary.steps_on_threads = choice.steps_on_threads();
  summary.steps_on_one_thread = choice.steps_on_one();
  summary.thread_trials = choice.trials();
  summary.trial_seconds_on_threads = choice.last_means()[0];
  summary.trial_seconds_on_one = choice.last_means()[1];
  summary.interrupted = interrupted;
  return summary;
}

}  // namespace mm::sim
