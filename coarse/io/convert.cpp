#include "coarse/io/convert.hpp"

#include <fmt/format.h>

#include "coarse/io/h5md_writer.hpp"
#include "coarse/io/trajectory_reader.hpp"

namespace mm::coarse::io {

ConvertReport convert_to_h5md(const std::string& input, const std::string& out, const ReadOptions& options, bool overwrite) {
  ConvertReport rep;
  rep.format = options.format == DumpFormat::automatic ? detect_format(input) : options.format;
  ReadOptions o = options;
  o.format = rep.format;
  const std::vector<Snapshot> frames = read_trajectory(input, o);
  H5mdWriterOptions w;
  w.overwrite = overwrite;
  w.creator = "micromacro convert";
  H5mdWriter writer(out, w);
  for (const Snapshot& s : frames) {
    writer.append(s);
    rep.contacts += s.contacts ? s.contacts->size() : 0;
  }
  writer.close();
  rep.frames = frames.size();
  rep.particles = frames.empty() ? 0 : frames.front().particles.size();
  return rep;
}

}  // namespace mm::coarse::io
