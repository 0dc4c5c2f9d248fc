#include "coarse/cli/cg_command.hpp"

#include <filesystem>
#include <fmt/format.h>

#include <memory>
#include <sstream>

#include "coarse/fields/cg_run.hpp"
#include "coarse/fields/fields_h5.hpp"
#include "coarse/io/h5md_reader.hpp"
#include "coarse/io/output_path.hpp"
#include "coarse/io/trajectory_reader.hpp"
#include "coarse/voronoi/power_cells.hpp"

namespace mm::coarse {

namespace {

struct CgCommandOptions {
  std::string input, out, kernel = "gaussian", grid = "32", profile, method = "auto", frames = ":",
              rattlers = "none";
  std::optional<double> width, width_mean_radius, cutoff;
  bool global = false, voronoi = false;
  int threads = 0;
  std::string format = "auto";
  io::ReadOptions read;
};

std::array<int, 3> parse_grid(const std::string& text) {
  std::array<int, 3> n{};
  std::istringstream in(text);
  int count = 0;
  for (std::string part; std::getline(in, part, ',');) {
    std::size_t used = 0;
    int v = 0;
    try {
      v = std::stoi(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != part.size() || used == 0 || v < 1 || count >= 3)
      throw std::invalid_argument(fmt::format("--grid `{}`: expected N or NX,NY,NZ (positive integers)", text));
    n[count++] = v;
  }
  if (count == 1) n[1] = n[2] = n[0];
  else if (count != 3) throw std::invalid_argument(fmt::format("--grid `{}`: expected N or NX,NY,NZ", text));
  return n;
}

void run(const CgCommandOptions& c) {
  if (c.out.empty() && !c.global) throw std::invalid_argument("--out is required (or use --global)");
  const std::vector<io::NamedPath> inputs{{"input", c.input}, {"--contacts", c.read.contacts}};
  io::check_output_path({"--out", c.out}, inputs);
  if (!c.out.empty() && std::filesystem::path(c.out).extension() != ".csv") {
    const std::string xdmf = fields_xdmf_path(c.out);
    if (xdmf == c.out)
      throw std::invalid_argument(fmt::format("--out {}: the grid's fields go to an HDF5 file and its "
                                              ".xdmf is written beside it: give fields.h5", c.out));
    io::check_output_path({fmt::format("the .xdmf of --out {}:", c.out), xdmf}, inputs);
  }
  CgRunOptions o;
  o.out = c.out;
  o.kernel = parse_kernel_type(c.kernel);
  o.width = c.width;
  o.width_mean_radius = c.width_mean_radius;
  o.cutoff = c.cutoff;
  o.grid = parse_grid(c.grid);
  o.profile = c.profile;
  o.global = c.global;
  o.method = parse_cg_method(c.method);
  o.frames = FrameRange::parse(c.frames);
  o.rattlers = parse_rattler_mode(c.rattlers);
  o.threads = c.threads;
  if (c.voronoi) o.cell_volumes = [](const Snapshot& s) { return compute_power_cells(s).cell_volume; };
  io::ReadOptions read = c.read;
  read.format = io::parse_dump_format(c.format);
  CgRunResult r;
  if (read.format == io::DumpFormat::h5md ||
      (read.format == io::DumpFormat::automatic && is_h5md_file(c.input))) {
    const H5mdReader reader(c.input);  // random access, one frame in memory
    r = run_cg(o, reader.frame_count(), [&](std::size_t f) { return reader.read_frame(f); }, c.input);
  } else {  // other engines' dumps (docs/dump-formats.md): read through, then select frames
    const std::vector<Snapshot> frames = io::read_trajectory(c.input, read);
    r = run_cg(o, frames.size(), [&](std::size_t f) { return frames[f]; }, c.input);
  }
  const auto& s = r.box_average.get("stress").values;
  fmt::print("cg: {} frame(s), kernel {} width {:.6g} cutoff {:.6g}, method {}\n", r.frames, c.kernel,
             r.width, r.cutoff, r.method);
  fmt::print("box average (compressive positive), stress = kinetic + contact:\n");
  for (int a = 0; a < 3; ++a) fmt::print("  {:+.9e} {:+.9e} {:+.9e}\n", s[3 * a], s[3 * a + 1], s[3 * a + 2]);
  fmt::print("pressure P = {:.9e}\nvolume fraction nu = {:.9f}\nC = {:.6f}  C4* = {:.6f}\n",
             (s[0] + s[4] + s[8]) / 3.0, r.mean_volume_fraction, r.mean_c, r.mean_c4);
  for (const auto& w : r.written) fmt::print("wrote {}\n", w);
}

}  // namespace

void add_cg_command(CLI::App& app) {
  auto o = std::make_shared<CgCommandOptions>();
  CLI::App* sub = app.add_subcommand("cg", "Coarse-grained continuum fields of a trajectory (fields.h5 + .xdmf)");
  sub->add_option("input", o->input, "Trajectory: micromacro H5MD, LAMMPS/LIGGGHTS atom dump (or `dump.*` "
                                     "pattern), MercuryDPM .data")->required();
  sub->add_option("--format", o->format, "auto|lammps|liggghts|mercurydpm|h5md (auto: by content)")
      ->capture_default_str();
  sub->add_option("--contacts", o->read.contacts, "Contact file: LAMMPS/LIGGGHTS dump local (or pattern), MercuryDPM .fstat");
  sub->add_option("--columns", o->read.contact_columns, "Contact-file column mapping (docs/dump-formats.md)");
  sub->add_option("--density", o->read.density, "Material density, for masses when the dump has none");
  sub->add_option("--radius", o->read.radius, "Particle radius when the dump has no radius/diameter column");
  sub->add_option("--out", o->out, "fields.h5 (grid; an .xdmf is written beside it) or .csv (profile)");
  sub->add_option("--kernel", o->kernel, "gaussian | lucy | heaviside")->capture_default_str();
  auto* w = sub->add_option("--width", o->width, "Kernel width W: its per-axis standard deviation");
  auto* wm = sub->add_option("--width-mean-radius", o->width_mean_radius, "Width as X times the mean radius <a>");
  auto* cut = sub->add_option("--cutoff", o->cutoff, "Kernel cutoff C in MercuryCG's convention");
  w->excludes(wm)->excludes(cut);
  wm->excludes(cut);
  sub->add_option("--grid", o->grid, "N or NX,NY,NZ nodes of the periodic grid")->capture_default_str();
  sub->add_option("--profile", o->profile, "Axes kept (x, y, z or two of them); the others are averaged");
  sub->add_flag("--global", o->global, "Box average only (printed; written if --out is given)");
  sub->add_flag("--voronoi", o->voronoi,
                "Also the local volume fraction from power cells (CGAL): voronoi_volume_fraction");
  sub->add_option("--method", o->method, "direct | fft | auto")->capture_default_str();
  sub->add_option("--frames", o->frames, "Frames A:B:S (B exclusive) or one index; time-averaged")
      ->capture_default_str();
  sub->add_option("--rattlers", o->rattlers, "none | once | iterative: removal of particles with < 4 contacts "
                                             "from the fabric and coordination fields")->capture_default_str();
  sub->add_option("--threads", o->threads, "OpenMP threads (0: OpenMP's default)");
  sub->callback([o] { run(*o); });
}

}  // namespace mm::coarse
