#pragma once
// Line-by-line reading of a text file, plain or gzip-compressed (zlib reads both transparently),
// that knows its file name and line number so that every parse error can name them.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace mm::coarse::io {

// Any problem with the content of an input file; the message starts with "file:line:".
class ParseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class TextSource {
 public:
  explicit TextSource(const std::string& path);
  ~TextSource();
  TextSource(const TextSource&) = delete;
  TextSource& operator=(const TextSource&) = delete;

  // Next line without its end-of-line characters; false at the end of the file.
  bool next(std::string_view& line);
  // Next line, or a ParseError saying what was expected there.
  std::string_view expect(const char* what);
  std::size_t line_number() const { return line_; }
  const std::string& path() const { return path_; }
  // Throws ParseError "path:line: what".
  [[noreturn]] void fail(const std::string& what) const;
  // Upper bound on the number of lines of at least min_bytes that the file can still hold: caps
  // reserve() calls driven by counts in headers (gzip inflates at most 1032:1).
  std::size_t max_lines(std::size_t min_bytes) const;

 private:
  void* file_ = nullptr;  // gzFile
  std::string path_;
  bool fill();  // more decompressed bytes into chunk_; false at end of file
  std::string buffer_;
  std::vector<char> chunk_;
  std::size_t chunk_pos_ = 0, chunk_end_ = 0;
  bool eof_ = false;
  std::size_t line_ = 0;
  std::uint64_t byte_bound_ = 0;
};

// Whitespace-separated tokens of a line (views into it).
void split_tokens(std::string_view line, std::vector<std::string_view>& out);

// Strict numbers: the whole token must be a finite number (no NaN, no inf, no trailing text).
double parse_double(const TextSource& src, std::string_view token, std::string_view what);
std::int64_t parse_int(const TextSource& src, std::string_view token, std::string_view what);

}  // namespace mm::coarse::io
