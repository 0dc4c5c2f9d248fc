#pragma once
// LAMMPS (and LIGGGHTS) text dumps, frame by frame, as raw tables: `dump custom` (ITEM: ATOMS) and
// `dump local` (ITEM: ENTRIES, or any `dump_modify label`). What the columns mean is decided by
// lammps_atoms.hpp / lammps_local.hpp; this layer only checks the structure. docs/dump-formats.md.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "coarse/io/text_source.hpp"
#include "coarse/snapshot.hpp"

namespace mm::coarse::io {

struct LammpsFrame {
  std::int64_t step = 0;
  std::optional<double> time;  // ITEM: TIME (dump_modify time yes)
  std::string units;           // ITEM: UNITS (dump_modify units yes)
  Box box;                     // lo/hi of the parallelepiped (not the bounding box), tilts, periodicity
  std::string label;           // "ATOMS", "ENTRIES", or a dump_modify label
  std::vector<std::string> columns;
  std::vector<double> values;  // rows x columns, row-major
  std::size_t rows = 0;
  std::string path;
  std::size_t first_line = 0;  // line of the first ITEM: of the frame
  std::size_t table_line = 0;  // line of the ITEM: ATOMS/ENTRIES header

  // Column index by name, or -1.
  int column(std::string_view name) const;
  double at(std::size_t row, std::size_t col) const { return values[row * columns.size() + col]; }
  // "path:line" of a table row, for messages.
  std::string where(std::size_t row) const;
};

class LammpsDumpReader {
 public:
  explicit LammpsDumpReader(const std::string& path);
  // Reads the next frame; false at a clean end of file. Throws ParseError on anything malformed.
  bool next(LammpsFrame& frame);
  const std::string& path() const { return src_.path(); }

 private:
  void read_box(LammpsFrame& f, std::string_view header);
  TextSource src_;
  std::vector<std::string_view> tokens_;
};

// All frames of one file.
std::vector<LammpsFrame> read_lammps_frames(const std::string& path);

}  // namespace mm::coarse::io
