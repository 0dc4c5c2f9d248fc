#pragma once
// A CSV file of named columns (observables.csv or any user table), read into columns.
//
// Format: the first line that is neither blank nor a `#` comment is the header of comma-separated
// column names; every later non-blank, non-comment line is one row with exactly as many fields.
// No quoting: a field is the text between commas, with surrounding blanks and a trailing CR removed.
// A column whose every cell is a number (std::from_chars syntax, incl. nan/inf) is numeric; any
// other column is kept as text. Asking for a column as numbers names file:line of its first
// non-number; asking for a missing column lists the columns the file has.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace mm::analysis {

struct CsvError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class CsvTable {
 public:
  // Reads `path`; refuses files over `max_bytes` (memory stays proportional to the file size).
  static CsvTable read(const std::string& path, std::size_t max_bytes = std::size_t{1} << 30);
  // Parses `text`; `source` names it in error messages (a path, or e.g. "<memory>").
  static CsvTable parse(std::string_view text, const std::string& source);

  const std::string& source() const { return source_; }
  const std::vector<std::string>& names() const { return names_; }
  std::size_t rows() const { return line_of_row_.size(); }
  bool has(const std::string& name) const;
  bool is_numeric(const std::string& name) const;
  // The column as numbers; throws CsvError naming the column (and file:line of a bad cell).
  const std::vector<double>& numbers(const std::string& name) const;
  // The cells of a text (non-numeric) column; throws CsvError if missing or numeric.
  const std::vector<std::string>& text(const std::string& name) const;
  // 1-based line in the source of a data row, for messages.
  int line_of_row(std::size_t row) const { return line_of_row_.at(row); }

 private:
  struct Column {
    std::string name;
    std::vector<double> values;      // NaN where a cell is not a number
    std::vector<std::string> cells;  // filled only for text columns
    int first_bad_line = 0;          // 0: every cell is a number
    std::string first_bad_cell;
  };
  const Column& column(const std::string& name) const;

  std::string source_;
  std::vector<std::string> names_;
  std::vector<Column> columns_;
  std::vector<int> line_of_row_;
};

}  // namespace mm::analysis
