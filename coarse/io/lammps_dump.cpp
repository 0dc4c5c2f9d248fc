#include "coarse/io/lammps_dump.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <fmt/ranges.h>

namespace mm::coarse::io {

namespace {
bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }
}  // namespace

int LammpsFrame::column(std::string_view name) const {
  for (std::size_t c = 0; c < columns.size(); ++c)
    if (columns[c] == name) return static_cast<int>(c);
  return -1;
}

std::string LammpsFrame::where(std::size_t row) const {
  return fmt::format("{}:{}", path, table_line + 1 + row);
}

LammpsDumpReader::LammpsDumpReader(const std::string& path) : src_(path) {}

void LammpsDumpReader::read_box(LammpsFrame& f, std::string_view header) {
  // "ITEM: BOX BOUNDS [xy xz yz] [pp pp pp]": the flags are p (periodic), f, s, m per side.
  split_tokens(header, tokens_);
  std::vector<std::string> words(tokens_.begin() + 3, tokens_.end());
  bool triclinic = false;
  if (words.size() >= 3 && words[0] == "xy" && words[1] == "xz" && words[2] == "yz") {
    triclinic = true;
    words.erase(words.begin(), words.begin() + 3);
  }
  if (!words.empty() && words.size() != 3)
    src_.fail(fmt::format("`{}`: expected three boundary flags like `pp pp pp`", header));
  for (int a = 0; a < 3; ++a) {
    if (words.empty()) { f.box.periodic[a] = true; continue; }  // very old dumps: no flags
    const std::string& w = words[a];
    if (w.size() != 2 || w.find_first_not_of("pfsm") != std::string::npos)
      src_.fail(fmt::format("`{}`: boundary flag `{}` is not one of p f s m per side", header, w));
    f.box.periodic[a] = (w == "pp");
  }
  double lo[3], hi[3], tilt[3] = {0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    const std::string_view line = src_.expect("a box bounds line");
    split_tokens(line, tokens_);
    if (tokens_.size() != (triclinic ? 3u : 2u))
      src_.fail(fmt::format("box bounds line `{}`: expected {} numbers", line, triclinic ? 3 : 2));
    lo[a] = parse_double(src_, tokens_[0], "box lower bound");
    hi[a] = parse_double(src_, tokens_[1], "box upper bound");
    if (triclinic) tilt[a] = parse_double(src_, tokens_[2], "box tilt factor");
  }
  if (triclinic) {
    // LAMMPS writes the bounding box of the tilted cell; undo that (LAMMPS Howto triclinic).
    const double xy = tilt[0], xz = tilt[1], yz = tilt[2];
    lo[0] -= std::min({0.0, xy, xz, xy + xz});
    hi[0] -= std::max({0.0, xy, xz, xy + xz});
    lo[1] -= std::min(0.0, yz);
    hi[1] -= std::max(0.0, yz);
    f.box.xy = xy;
    f.box.xz = xz;
    f.box.yz = yz;
  }
  for (int a = 0; a < 3; ++a) {
    if (!(hi[a] > lo[a])) src_.fail(fmt::format("box axis {}: upper bound {} is not above lower {}", "xyz"[a], hi[a], lo[a]));
    f.box.lo[a] = lo[a];
    f.box.hi[a] = hi[a];
  }
}

bool LammpsDumpReader::next(LammpsFrame& f) {
  f = LammpsFrame{};
  f.path = src_.path();
  std::string_view line;
  // skip blank lines between frames
  do {
    if (!src_.next(line)) return false;
  } while (line.find_first_not_of(" \t\r") == std::string_view::npos);
  f.first_line = src_.line_number();
  bool have_step = false, have_count = false, have_box = false;
  std::uint64_t count = 0;
  std::string count_label;
  for (;;) {
    if (!starts_with(line, "ITEM: ")) src_.fail(fmt::format("`{}`: expected an `ITEM:` line", line.substr(0, 80)));
    const std::string_view item = line.substr(6);
    if (item == "TIMESTEP") {
      split_tokens(src_.expect("the time step"), tokens_);
      if (tokens_.size() != 1) src_.fail("expected one integer time step");
      f.step = parse_int(src_, tokens_[0], "time step");
      have_step = true;
    } else if (item == "TIME") {
      split_tokens(src_.expect("the time"), tokens_);
      if (tokens_.size() != 1) src_.fail("expected one number (the time)");
      f.time = parse_double(src_, tokens_[0], "time");
    } else if (item == "UNITS") {
      split_tokens(src_.expect("the units name"), tokens_);
      if (tokens_.size() != 1) src_.fail("expected one word (the units style)");
      f.units = std::string(tokens_[0]);
    } else if (starts_with(item, "NUMBER OF ")) {
      count_label = std::string(item.substr(10));
      split_tokens(src_.expect("the number of rows"), tokens_);
      if (tokens_.size() != 1) src_.fail("expected one integer count");
      const std::int64_t n = parse_int(src_, tokens_[0], "row count");
      if (n < 0) src_.fail(fmt::format("negative count {}", n));
      count = static_cast<std::uint64_t>(n);
      have_count = true;
    } else if (starts_with(item, "BOX BOUNDS")) {
      read_box(f, line);
      have_box = true;
    } else {
      // the table header: ITEM: ATOMS id type ... / ITEM: ENTRIES c_1 ...
      split_tokens(item, tokens_);
      if (!have_count || tokens_.empty() || tokens_[0] != count_label)
        src_.fail(fmt::format("`{}`: unknown item (expected TIMESTEP, TIME, UNITS, NUMBER OF ..., BOX BOUNDS or the table of the counted {})",
                              line.substr(0, 80), have_count ? count_label : "rows"));
      if (!have_step || !have_box) src_.fail("table before ITEM: TIMESTEP and ITEM: BOX BOUNDS");
      f.label = count_label;
      for (std::size_t t = 1; t < tokens_.size(); ++t) f.columns.emplace_back(tokens_[t]);
      if (f.columns.empty()) src_.fail("table header names no columns");
      for (std::size_t a = 0; a < f.columns.size(); ++a)
        for (std::size_t b = a + 1; b < f.columns.size(); ++b)
          if (f.columns[a] == f.columns[b]) src_.fail(fmt::format("column `{}` appears twice", f.columns[a]));
      break;
    }
    line = src_.expect("the next ITEM: line");
  }
  f.table_line = src_.line_number();
  const std::size_t ncol = f.columns.size();
  const std::size_t min_row_bytes = 2 * ncol;  // "0 " per value at the very least
  const std::size_t possible = src_.max_lines(min_row_bytes);
  if (count > possible)
    src_.fail(fmt::format("header says {} {} but the file can hold at most {} rows of {} columns", count, count_label, possible, ncol));
  f.rows = static_cast<std::size_t>(count);
  f.values.reserve(std::min<std::size_t>(f.rows * ncol, std::size_t{1} << 22));  // grows with real rows
  for (std::size_t r = 0; r < f.rows; ++r) {
    const std::string_view row = src_.expect(fmt::format("row {} of {} {}", r + 1, f.rows, count_label).c_str());
    split_tokens(row, tokens_);
    if (tokens_.size() != ncol) {
      if (!tokens_.empty() && tokens_[0] == "ITEM:")
        src_.fail(fmt::format("found `{}` after {} of the {} {} rows the header announced", row.substr(0, 60), r, f.rows, count_label));
      src_.fail(fmt::format("{} values, expected {} ({})", tokens_.size(), ncol, fmt::join(f.columns, " ")));
    }
    for (std::size_t c = 0; c < ncol; ++c) f.values.push_back(parse_double(src_, tokens_[c], f.columns[c]));
  }
  return true;
}

std::vector<LammpsFrame> read_lammps_frames(const std::string& path) {
  LammpsDumpReader reader(path);
  std::vector<LammpsFrame> frames;
  LammpsFrame f;
  while (reader.next(f)) frames.push_back(std::move(f));
  return frames;
}

}  // namespace mm::coarse::io
