#include "sim/cli/run_command.hpp"

#include <cstdlib>
#include <fmt/format.h>
#include <memory>
#include <omp.h>

#include "sim/engine/scene_runner.hpp"
#include "sim/scene/scene.hpp"

namespace mm::sim {

namespace {
struct RunCommandOptions {
  std::string scene, out;
  bool overwrite = false, quiet = false, resume = false, repeatable = false;
  int threads = 0;
};

// One thread unless asked: a second OpenMP thread pays only where the host gives it a core of its
// own and places it well (1.20-1.74 x on the benchmark scene, twenty-third round); the run then
// times threads against one thread and keeps the faster (docs/performance.md).
void choose_threads(int requested) {
  if (requested > 0) omp_set_num_threads(requested);
  else if (std::getenv("OMP_NUM_THREADS") == nullptr) omp_set_num_threads(1);
}
}  // namespace

void add_run_command(CLI::App& app) {
  auto o = std::make_shared<RunCommandOptions>();
  CLI::App* sub = app.add_subcommand("run", "Run a scene file's protocol (DEM)");
  sub->add_option("scene", o->scene, "Scene file (TOML)")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", o->out, "Output folder: observables.csv, trajectory.h5, checkpoint.mmck")->required();
  sub->add_flag("--overwrite", o->overwrite, "Replace an earlier run's results in --out");
  sub->add_option("--threads", o->threads,
                  "OpenMP threads (default: OMP_NUM_THREADS if set, else 1; see docs/performance.md)")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--resume", o->resume,
                "Continue the run in --out from its checkpoint.mmck (same scene; bit-identical results)");
  sub->add_flag("--quiet", o->quiet, "No progress line");
  sub->add_flag("--repeatable", o->repeatable,
                "With threads, no timing decides whether a step runs on them or how they cut the work: "
                "a second run on as many threads repeats the pressure and energy sums to the last bit "
                "(the trajectory repeats either way); slower on a loaded machine or uneven cores");
  sub->callback([o] {
    choose_threads(o->threads);
    const Scene scene = read_scene(o->scene);
    RunOptions options{o->out, o->overwrite, !o->quiet};
    options.resume = o->resume;
    options.repeatable = o->repeatable;
    const RunSummary s = run_scene(scene, options);
    if (s.resumed_from_step >= 0) fmt::print("{}: resumed from the checkpoint at step {}\n", o->scene, s.resumed_from_step);
    fmt::print("{}: {} steps in {:.1f} s ({:.0f} steps/s), final nu = {:.5f}, {} neighbour builds, {} spatial sorts\n",
               o->scene, s.steps, s.wall_seconds, s.steps / std::max(s.wall_seconds, 1e-9),
               s.final_volume_fraction, s.neighbor_builds, s.spatial_sorts);
    if (s.phases.size() > 1)
      for (const PhaseSummary& ph : s.phases)
        fmt::print("{}: phase {} ({}): {} steps in {:.6g} s ({:.0f} steps/s), {} neighbour builds\n", o->scene,
                   ph.index, ph.kind, ph.steps, ph.wall_seconds, ph.steps / std::max(ph.wall_seconds, 1e-9),
                   ph.neighbor_builds);
    if (s.steps_on_threads + s.steps_on_one_thread > 0) {
      fmt::print("{}: {} steps could run on {} threads: {} did, {} ran on one", o->scene,
                 s.steps_on_threads + s.steps_on_one_thread, omp_get_max_threads(), s.steps_on_threads,
                 s.steps_on_one_thread);
      if (s.thread_trials > 0)
        fmt::print(" ({} timing trials; the last: {:.1f} us a step on the threads, {:.1f} on one)", s.thread_trials,
                   1e6 * s.trial_seconds_on_threads, 1e6 * s.trial_seconds_on_one);
      fmt::print("\n");
    }
    if (s.checkpoints > 0)
      fmt::print("{}: {} checkpoints, {:.2f} MB each, {:.1f} ms per write (outputs flushed and fsynced)\n",
                 o->scene, s.checkpoints, s.checkpoint_bytes / 1e6, 1e3 * s.checkpoint_seconds / s.checkpoints);
    if (s.interrupted)
      throw std::runtime_error(fmt::format("stopped by a signal; the results up to step {} are in {}, "
                                           "continue with --resume",
                                           s.final_step, o->out));
  });
}

}  // namespace mm::sim
