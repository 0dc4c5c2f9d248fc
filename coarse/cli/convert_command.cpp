#include "coarse/cli/convert_command.hpp"

#include <fmt/format.h>
#include <memory>

#include "coarse/io/convert.hpp"
#include "coarse/io/output_path.hpp"

namespace mm::coarse {

namespace {
struct ConvertOptions {
  std::string input, out, format = "auto";
  io::ReadOptions read;
  bool overwrite = false;
};
}  // namespace

void add_convert_command(CLI::App& app) {
  auto o = std::make_shared<ConvertOptions>();
  CLI::App* sub = app.add_subcommand("convert", "Convert a LAMMPS, LIGGGHTS or MercuryDPM dump into an H5MD trajectory");
  sub->add_option("input", o->input, "Atom dump, `dump.*.txt` pattern, MercuryDPM .data (or .fstat), or H5MD")->required();
  sub->add_option("--out", o->out, "H5MD file to write")->required();
  sub->add_option("--format", o->format, "auto|lammps|liggghts|mercurydpm|h5md (auto: by content)");
  sub->add_option("--contacts", o->read.contacts, "Contact file: LAMMPS/LIGGGHTS dump local (or pattern), MercuryDPM .fstat");
  sub->add_option("--columns", o->read.contact_columns,
                  "Contact columns: lammps-granular | liggghts[:KEYWORDS] | 'i=COL j=COL f=C,C,C' or 'fn=.. ft=..'");
  sub->add_option("--density", o->read.density, "Material density, for masses when the dump has none");
  sub->add_option("--radius", o->read.radius, "Particle radius when the dump has no radius/diameter column");
  sub->add_flag("--keep-zero-force", o->read.keep_zero_force_contacts, "Keep contact rows whose force is exactly zero");
  sub->add_flag("--overwrite", o->overwrite, "Replace --out if it exists");
  sub->callback([o] {
    io::check_output_path({"--out", o->out}, {{"input", o->input}, {"--contacts", o->read.contacts}});
    o->read.format = io::parse_dump_format(o->format);
    const io::ConvertReport r = io::convert_to_h5md(o->input, o->out, o->read, o->overwrite);
    fmt::print("wrote {}: {} frames of {} particles, {} contacts in all (input format {})\n", o->out, r.frames,
               r.particles, r.contacts, io::to_string(r.format));
  });
}

}  // namespace mm::coarse
