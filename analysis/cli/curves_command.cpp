#include "analysis/cli/curves_command.hpp"

#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <memory>

#include "analysis/cli/trajectory_options.hpp"
#include "analysis/curves/macro_curves.hpp"
#include "coarse/io/output_path.hpp"

namespace mm::analysis {

namespace {

struct CurvesCommandOptions {
  std::string input, out;
  TrajectoryOptionStrings traj;
  bool overwrite = false;
};

void run_curves_command(const CurvesCommandOptions& c) {
  coarse::io::check_output_path({"--out", c.out}, {{"input", c.input}, {"--contacts", c.traj.macro.read.contacts}});
  if (!c.overwrite && std::filesystem::exists(c.out))
    throw std::runtime_error(fmt::format("{} exists: refusing to overwrite it (use --overwrite)", c.out));
  const MacroOptions o = macro_options(c.traj);
  const std::string text = macro_curve_csv(c.input, o);
  const std::string tmp = c.out + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error(fmt::format("{}: cannot write", tmp));
  }
  std::filesystem::rename(tmp, c.out);  // whole file or nothing
  const auto rows = static_cast<long>(std::count(text.begin(), text.end(), '\n')) - 1;
  fmt::print("{}: {} rows -> {}\n", c.input, rows, c.out);
}

}  // namespace

void add_curves_command(CLI::App& app) {
  auto o = std::make_shared<CurvesCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "curves", "Macroscopic curves of a trajectory: nu, P*, C, C4*, rattler-free C, fractions -> CSV");
  sub->add_option("input", o->input, "Trajectory: trajectory.h5, LAMMPS/LIGGGHTS dump (pattern), MercuryDPM .data")
      ->required();
  sub->add_option("--out", o->out, "Output CSV (the columns of observables.csv)")->required();
  sub->add_flag("--overwrite", o->overwrite, "Replace an existing --out");
  add_trajectory_options(*sub, o->traj);
  sub->callback([o] { run_curves_command(*o); });
}

}  // namespace mm::analysis
