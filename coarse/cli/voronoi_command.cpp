#include "coarse/cli/voronoi_command.hpp"

#include <fmt/format.h>

#include <memory>

#include "coarse/voronoi/voronoi_file.hpp"

namespace mm::coarse {

namespace {

struct VoronoiOptions {
  std::string input, out;
  long frame = 0;
  std::string method = "auto";
};

PowerCellMethod method_named(const std::string& name) {
  if (name == "periodic") return PowerCellMethod::periodic;
  if (name == "images") return PowerCellMethod::images;
  return PowerCellMethod::automatic;
}

void run_voronoi(const VoronoiOptions& o) {
  const VoronoiFileSummary s = voronoi_file(o.input, o.frame, o.out, method_named(o.method));
  fmt::print("wrote {} ({} particles, {} hidden, method {})\n", o.out, s.particles, s.hidden, s.method);
  fmt::print("global volume fraction {:.10g} (sum of ball volumes / box volume)\n", s.volume_fraction);
  fmt::print("overlap-corrected volume fraction {:.10g} (union of balls / box volume)\n",
             s.overlap_corrected_volume_fraction);
  fmt::print("sum of cell volumes / box volume - 1 = {:.3g}\n", s.cell_volume_sum_error);
  if (s.overlap_correction_inexact > 0)
    fmt::print("note: {} particles have intersecting caps (triple overlaps): their overlap-corrected "
               "value is a lower bound\n", s.overlap_correction_inexact);
}

}  // namespace

void add_voronoi_command(CLI::App& app) {
  auto opts = std::make_shared<VoronoiOptions>();
  CLI::App* sub = app.add_subcommand(
      "voronoi", "Power (radical Voronoi) cells of a periodic sphere packing: per-particle CSV");
  sub->add_option("input", opts->input,
                  "trajectory.h5 (H5MD), a LAMMPS/LIGGGHTS/MercuryDPM dump, or a sphere text file: "
                  "`# box xmin xmax ymin ymax zmin zmax`, then `[id] x y z r` lines")
      ->required()->check(CLI::ExistingFile);
  sub->add_option("--out", opts->out,
                  "Output CSV: id,radius,cell_volume,local_volume_fraction,local_volume_fraction_overlap_corrected,neighbours")
      ->required();
  sub->add_option("--frame", opts->frame, "Frame of the trajectory, from 0 (default 0; a text file has only 0)");
  sub->add_option("--method", opts->method,
                  "auto (CGAL periodic triangulation if it ends 1-sheeted, else images) | periodic | "
                  "images (docs/voronoi.md)")
      ->check(CLI::IsMember({"auto", "periodic", "images"}));
  sub->callback([opts] { run_voronoi(*opts); });
}

}  // namespace mm::coarse
