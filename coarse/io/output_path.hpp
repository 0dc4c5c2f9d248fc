#pragma once
// The check every subcommand makes on its output before writing anything. The writers put
// OUT.tmp (or OUT.part) and rename it over OUT: an OUT that is one of the command's inputs would
// be replaced (the trajectory or the CSV lost), and an OUT that is a directory makes the rename
// fail with a bare filesystem error and leaves OUT.tmp behind.
#include <string>
#include <vector>

namespace mm::coarse::io {

// A path given on the command line, and the option or argument that gave it (for the message).
struct NamedPath {
  std::string option;  // "--out", "input", "--contacts", ...
  std::string path;    // empty: not given, ignored
};

// True when `a` and `b` name the same file: std::filesystem::equivalent when both exist (hard
// links, symbolic links, `./x` and `x`), else their weakly canonical paths are equal.
bool same_file(const std::string& a, const std::string& b);

// Throws std::invalid_argument naming both paths when `out` is the same file as one of
// `inputs` (an input with `*` stands for every file it matches, a MercuryDPM .data, .fstat or
// .restart also for the others of its stem, which the reader opens), and naming `out` when it is
// an existing directory.
void check_output_path(const NamedPath& out, const std::vector<NamedPath>& inputs);

}  // namespace mm::coarse::io
