#pragma once
// `micromacro convert`: any readable dump -> our H5MD trajectory (docs/dump-formats.md).
#include <cstddef>
#include <string>

#include "coarse/io/read_options.hpp"

namespace mm::coarse::io {

struct ConvertReport {
  DumpFormat format = DumpFormat::automatic;  // the one detected or given
  std::size_t frames = 0, particles = 0, contacts = 0;  // contacts summed over frames
};

// Reads `input` (format detection unless options.format says otherwise) and writes every frame to
// `out` through H5mdWriter. Refuses to replace an existing `out` unless overwrite.
ConvertReport convert_to_h5md(const std::string& input, const std::string& out, const ReadOptions& options, bool overwrite);

}  // namespace mm::coarse::io
