#include "analysis/cli/jam_command.hpp"

#include <cmath>
#include <fmt/format.h>
#include <memory>
#include <sstream>

#include "analysis/cli/finite_number.hpp"
#include "analysis/cli/trajectory_options.hpp"
#include "analysis/jamming/fit_report.hpp"
#include "analysis/jamming/jam_analysis.hpp"
#include "coarse/io/output_path.hpp"

namespace mm::analysis {

namespace {

struct JamCommandOptions {
  JamOptions jam;
  std::string branch = "compression";
  std::string window;  // "LO,HI"
  long phase = -1;
  TrajectoryOptionStrings traj;
};

FitWindow parse_window(const std::string& text) {
  std::istringstream in(text);
  double lo = 0, hi = 0;
  char comma = 0;
  if (!(in >> lo >> comma >> hi) || comma != ',' || !(lo < hi) || !in.eof() || !std::isfinite(lo) ||
      !std::isfinite(hi))
    throw std::invalid_argument(fmt::format("--window `{}`: expected LO,HI with LO < HI, both finite", text));
  return {lo, hi};
}

void run_jam_command(JamCommandOptions& o) {
  coarse::io::check_output_path({"--out", o.jam.out},
                                {{"input", o.jam.input}, {"--contacts", o.traj.macro.read.contacts}});
  o.jam.branch = parse_branch(o.branch);
  if (!o.window.empty()) o.jam.fit.window = parse_window(o.window);
  if (o.phase >= 0) o.jam.phase = o.phase;
  o.jam.curves = macro_options(o.traj);
  const JamReport report = run_jam(o.jam);
  fmt::print("{}: {} branch (split by {}), {}: {} rows, nu {:.4f}-{:.4f}\n", o.jam.input,
             branch_name(o.jam.branch), report.split_method, report.selection, report.rows,
             report.nu_min, report.nu_max);
  for (const auto& e : report.estimates) fmt::print("{}\n", summary_line(e));
  fmt::print("wrote {}\n", o.jam.out);
}

}  // namespace

void add_jam_command(CLI::App& app) {
  auto opts = std::make_shared<JamCommandOptions>();
  JamOptions& j = opts->jam;
  CLI::App* sub = app.add_subcommand(
      "jam", "Jamming density phi_J from a curve P*(nu), C*(nu): onset, law fits, joint fit");
  sub->add_option("input", j.input, "CSV with a header of column names (e.g. observables.csv), or a trajectory "
                  "(trajectory.h5, LAMMPS/LIGGGHTS/MercuryDPM dumps; see `micromacro curves`)")
      ->required();
  sub->add_option("--out", j.out, "Output JSON with every estimator")->required();
  sub->add_option("--phi", j.phi_column, "Column of the volume fraction")->capture_default_str();
  sub->add_option("--p", j.p_column, "Column of the pressure P*")->capture_default_str();
  sub->add_option("--c", j.c_column, "Column of the coordination number")->capture_default_str();
  sub->add_option("--branch", opts->branch, "compression or decompression")
      ->check(CLI::IsMember({"compression", "decompression"}))->capture_default_str();
  sub->add_option("--method", j.method, "onset, pressure, coordination, joint or all")
      ->check(CLI::IsMember({"onset", "pressure", "coordination", "joint", "all"}))
      ->capture_default_str();
  sub->add_option("--bootstrap", j.fit.bootstrap, "Residual-bootstrap resamples (0: none)")
      ->check(CLI::Range(0, 100000))->capture_default_str();
  sub->add_option("--seed", j.fit.seed, "Seed of the bootstrap")->capture_default_str();
  sub->add_option("--window", opts->window, "Fit window LO,HI in nu (default: onset to onset + width)");
  sub->add_option("--window-width", j.fit.window_width, "Width of the default fit window")
      ->check(FiniteNumber)->check(CLI::PositiveNumber)->capture_default_str();
  sub->add_option("--phase", opts->phase,
                  "Use only the rows of this phase index (column `phase`); default: the phase of "
                  "the branch spanning the widest nu range");
  sub->add_flag("--all-phases", j.all_segments, "Use every phase of the branch together");
  sub->add_option("--floor-fraction", j.onset.floor_fraction,
                  "Lowest-nu fraction of the points that sets the noise floor")
      ->check(FiniteNumber)->check(CLI::Range(0.01, 0.9))->capture_default_str();
  sub->add_option("--floor-k", j.onset.floor_k, "Noise floor = median + k * MAD")
      ->check(FiniteNumber)->check(CLI::NonNegativeNumber)->capture_default_str();
  add_trajectory_options(*sub, opts->traj);
  sub->callback([opts] { run_jam_command(*opts); });
}

}  // namespace mm::analysis
