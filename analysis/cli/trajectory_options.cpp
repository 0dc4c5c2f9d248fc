#include "analysis/cli/trajectory_options.hpp"

#include "analysis/cli/finite_number.hpp"

namespace mm::analysis {

void add_trajectory_options(CLI::App& sub, TrajectoryOptionStrings& t) {
  sub.add_option("--format", t.format, "Trajectory format: auto|lammps|liggghts|mercurydpm|h5md")
      ->capture_default_str();
  sub.add_option("--contacts", t.macro.read.contacts, "Contact file: LAMMPS/LIGGGHTS dump local (or pattern), MercuryDPM .fstat");
  sub.add_option("--columns", t.macro.read.contact_columns, "Contact-file column mapping (docs/dump-formats.md)");
  sub.add_option("--density", t.macro.read.density, "Material density, for masses when the dump has none")
      ->check(FiniteNumber);
  sub.add_option("--radius", t.macro.read.radius, "Particle radius when the dump has no radius column")
      ->check(FiniteNumber);
  sub.add_option("--k", t.macro.k, "Normal contact stiffness k, for P* = P/(k/(2<a>)) of a foreign trajectory")
      ->check(FiniteNumber)->check(CLI::PositiveNumber);
  sub.add_option("--min-contacts", t.macro.min_contacts, "Rattler threshold of the iterative correction")
      ->check(CLI::Range(1, 12))->capture_default_str();
  sub.add_flag("--frames", t.frames, "Our trajectory.h5: compute from its frames, not its observables series");
}

MacroOptions macro_options(const TrajectoryOptionStrings& t) {
  MacroOptions m = t.macro;
  m.read.format = coarse::io::parse_dump_format(t.format);
  m.use_observables = !t.frames;
  return m;
}

}  // namespace mm::analysis
