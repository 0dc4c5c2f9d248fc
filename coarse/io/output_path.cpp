#include "coarse/io/output_path.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <stdexcept>
#include <system_error>

#include "coarse/io/text_source.hpp"
#include "coarse/io/trajectory_reader.hpp"

namespace mm::coarse::io {

namespace fs = std::filesystem;

namespace {

// weakly_canonical without throwing: an unreadable parent falls back to the absolute path.
fs::path comparable(const std::string& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(p, ec);
  if (ec) c = fs::absolute(p, ec).lexically_normal();
  return c;
}

// A MercuryDPM run is three files of one stem, and the reader opens the others by itself: the
// .data beside a given .fstat or .restart, the .fstat and .restart beside a given .data.
std::vector<std::string> mercury_companions(const std::string& input) {
  fs::path p(input);
  const bool gz = p.extension() == ".gz";
  if (gz) p.replace_extension();
  const std::string ext = p.extension().string();
  if (ext != ".data" && ext != ".fstat" && ext != ".restart") return {};
  std::vector<std::string> out;
  for (const char* other : {".data", ".fstat", ".restart"}) {
    if (ext == other) continue;
    for (const bool zipped : {false, true}) {
      const std::string f = fs::path(p).replace_extension(other).string() + (zipped ? ".gz" : "");
      std::error_code ec;
      if (fs::exists(f, ec)) out.push_back(f);
    }
  }
  return out;
}

// The files an input names: a pattern's matches (dump.*.txt), as the readers expand it, and the
// MercuryDPM files read beside it. A pattern that matches nothing, or a bad one, is left to the
// reader to report.
std::vector<std::string> files_of(const std::string& input) {
  std::vector<std::string> files{input};
  if (input.find('*') != std::string::npos) {
    try {
      files = expand_pattern(input);
    } catch (const ParseError&) {
    }
  }
  for (const std::string& f : mercury_companions(input)) files.push_back(f);
  return files;
}

}  // namespace

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) {
    const bool same = fs::equivalent(a, b, ec);
    if (!ec) return same;
  }
  return comparable(a) == comparable(b);
}

void check_output_path(const NamedPath& out, const std::vector<NamedPath>& inputs) {
  if (out.path.empty()) return;
  std::error_code ec;
  if (fs::is_directory(out.path, ec))
    throw std::invalid_argument(fmt::format("{} {} is a directory: give the file to write", out.option, out.path));
  for (const NamedPath& in : inputs) {
    if (in.path.empty()) continue;
    for (const std::string& file : files_of(in.path))
      if (same_file(out.path, file))
        throw std::invalid_argument(fmt::format(
            "{} {} is the same file as the {} {}{}: refusing to replace an input", out.option, out.path,
            in.option, in.path, file == in.path ? "" : fmt::format(" (its file {})", file)));
  }
}

}  // namespace mm::coarse::io
