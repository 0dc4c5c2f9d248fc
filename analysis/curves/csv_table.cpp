#include "analysis/curves/csv_table.hpp"

#include <charconv>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <system_error>

namespace mm::analysis {

namespace {

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

// Splits one line at commas into `fields` (views into the line, trimmed).
void split_fields(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

bool parse_number(std::string_view cell, double& value) {
  if (cell.empty()) return false;
  if (cell.front() == '+') cell.remove_prefix(1);  // from_chars refuses a leading '+'
  const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  return ec == std::errc{} && end == cell.data() + cell.size();
}

bool skipped(std::string_view line) {
  const std::string_view t = trim(line);
  return t.empty() || t.front() == '#';
}

}  // namespace

CsvTable CsvTable::read(const std::string& path, std::size_t max_bytes) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw CsvError(fmt::format("{}: cannot read ({})", path, ec.message()));
  if (size > max_bytes)
    throw CsvError(fmt::format("{}: {} bytes is more than the {} bytes a table may have", path,
                               size, max_bytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CsvError(fmt::format("{}: cannot open", path));
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  text.resize(static_cast<std::size_t>(in.gcount()));  // a file that shrank meanwhile
  return parse(text, path);
}

CsvTable CsvTable::parse(std::string_view text, const std::string& source) {
  CsvTable table;
  table.source_ = source;
  std::vector<std::string_view> fields;
  bool have_header = false;
  int line_number = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const auto newline = text.find('\n', pos);
    const std::string_view line =
        text.substr(pos, newline == std::string_view::npos ? std::string_view::npos : newline - pos);
    pos = newline == std::string_view::npos ? text.size() : newline + 1;
    ++line_number;
    if (skipped(line)) continue;
    split_fields(line, fields);
    if (!have_header) {
      for (const auto name : fields) {
        if (name.empty())
          throw CsvError(fmt::format("{}:{}: empty column name in the header", source, line_number));
        for (const auto& known : table.names_)
          if (known == name)
            throw CsvError(fmt::format("{}:{}: column `{}` appears twice in the header", source,
                                       line_number, name));
        table.names_.emplace_back(name);
        table.columns_.push_back(Column{std::string(name), {}, {}, 0, {}});
      }
      have_header = true;
      continue;
    }
    if (fields.size() != table.columns_.size())
      throw CsvError(fmt::format("{}:{}: {} fields, but the header names {} columns", source,
                                 line_number, fields.size(), table.columns_.size()));
    for (std::size_t c = 0; c < fields.size(); ++c) {
      Column& col = table.columns_[c];
      double value = std::numeric_limits<double>::quiet_NaN();
      if (!parse_number(fields[c], value)) {
        value = std::numeric_limits<double>::quiet_NaN();
        if (col.first_bad_line == 0) {
          col.first_bad_line = line_number;
          col.first_bad_cell = std::string(fields[c].substr(0, 80));
        }
      }
      col.values.push_back(value);
    }
    table.line_of_row_.push_back(line_number);
  }
  if (!have_header) throw CsvError(fmt::format("{}: no header line (the file has no data)", source));

  // Second pass only for text columns: keep their cells as strings.
  bool any_text = false;
  for (const auto& col : table.columns_) any_text = any_text || col.first_bad_line != 0;
  if (!any_text) return table;
  for (auto& col : table.columns_)
    if (col.first_bad_line != 0) col.cells.reserve(table.rows());
  bool header_seen = false;
  pos = 0;
  while (pos < text.size()) {
    const auto newline = text.find('\n', pos);
    const std::string_view line =
        text.substr(pos, newline == std::string_view::npos ? std::string_view::npos : newline - pos);
    pos = newline == std::string_view::npos ? text.size() : newline + 1;
    if (skipped(line)) continue;
    if (!header_seen) {
      header_seen = true;
      continue;
    }
    split_fields(line, fields);
    for (std::size_t c = 0; c < fields.size(); ++c)
      if (table.columns_[c].first_bad_line != 0) table.columns_[c].cells.emplace_back(fields[c]);
  }
  return table;
}

bool CsvTable::has(const std::string& name) const {
  for (const auto& n : names_)
    if (n == name) return true;
  return false;
}

const CsvTable::Column& CsvTable::column(const std::string& name) const {
  for (const auto& col : columns_)
    if (col.name == name) return col;
  std::string known;
  for (const auto& n : names_) known += (known.empty() ? "" : ", ") + n;
  throw CsvError(fmt::format("{}: no column `{}` (the header has: {})", source_, name, known));
}

bool CsvTable::is_numeric(const std::string& name) const {
  return column(name).first_bad_line == 0;
}

const std::vector<double>& CsvTable::numbers(const std::string& name) const {
  const Column& col = column(name);
  if (col.first_bad_line != 0)
    throw CsvError(fmt::format("{}:{}: column `{}`: `{}` is not a number", source_,
                               col.first_bad_line, name, col.first_bad_cell));
  return col.values;
}

const std::vector<std::string>& CsvTable::text(const std::string& name) const {
  const Column& col = column(name);
  if (col.first_bad_line == 0)
    throw CsvError(fmt::format("{}: column `{}` holds numbers, not text", source_, name));
  return col.cells;
}

}  // namespace mm::analysis
