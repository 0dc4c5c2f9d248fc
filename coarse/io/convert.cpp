#include "coarse/io/convert.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <stdexcept>

#include "coarse/io/h5md_writer.hpp"
#include "coarse/io/trajectory_reader.hpp"

namespace mm::coarse::io {

ConvertReport convert_to_h5md(const std::string& input, const std::string& out, const ReadOptions& options, bool overwrite) {
  ConvertReport rep;
  rep.format = options.format == DumpFormat::automatic ? detect_format(input) : options.format;
  ReadOptions o = options;
  o.format = rep.format;
  if (!overwrite && std::filesystem::exists(out))
    throw std::runtime_error(fmt::format("{}: exists; give --overwrite to replace it", out));
  const auto source = open_trajectory(input, o);  // one frame in memory at a time
  // Written beside `out` and renamed at the end: a bad frame leaves no half-converted file.
  const std::string part = out + ".part";
  H5mdWriterOptions w;
  w.overwrite = true;
  w.creator = "micromacro convert";
  try {
    H5mdWriter writer(part, w);
    Snapshot s;
    while (source->next(s)) {
      writer.append(s);
      if (rep.frames++ == 0) rep.particles = s.particles.size();
      rep.contacts += s.contacts ? s.contacts->size() : 0;
    }
    writer.close();
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(part, ec);
    throw;
  }
  std::filesystem::rename(part, out);
  return rep;
}

}  // namespace mm::coarse::io
