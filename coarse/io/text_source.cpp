#include "coarse/io/text_source.hpp"

#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>

namespace mm::coarse::io {

namespace {
constexpr std::size_t kMaxLineBytes = 1u << 20;  // no real dump line is near 1 MiB
}

TextSource::TextSource(const std::string& path) : path_(path) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (ec) throw ParseError(fmt::format("{}: cannot open ({})", path, ec.message()));
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw ParseError(fmt::format("{}: cannot open", path));
  gzbuffer(f, 1u << 17);
  file_ = f;
  unsigned char magic[2] = {0, 0};
  const bool gz = [&] {
    FILE* raw = std::fopen(path.c_str(), "rb");
    if (!raw) return false;
    const bool ok = std::fread(magic, 1, 2, raw) == 2 && magic[0] == 0x1f && magic[1] == 0x8b;
    std::fclose(raw);
    return ok;
  }();
  byte_bound_ = gz ? static_cast<std::uint64_t>(bytes) * 1032u : static_cast<std::uint64_t>(bytes);
}

TextSource::~TextSource() {
  if (file_) gzclose(static_cast<gzFile>(file_));
}

bool TextSource::next(std::string_view& line) {
  gzFile f = static_cast<gzFile>(file_);
  buffer_.clear();
  char chunk[8192];
  bool got = false;
  while (gzgets(f, chunk, sizeof chunk)) {
    got = true;
    const std::size_t n = std::char_traits<char>::length(chunk);
    buffer_.append(chunk, n);
    if (n > 0 && chunk[n - 1] == '\n') break;
    if (buffer_.size() > kMaxLineBytes) {
      ++line_;
      fail("line longer than 1 MiB: not a text dump");
    }
  }
  if (!got) {
    int err = Z_OK;
    const char* msg = gzerror(f, &err);
    if (err != Z_OK && err != Z_STREAM_END)
      throw ParseError(fmt::format("{}:{}: read error after this line ({})", path_, line_, msg));
    return false;
  }
  ++line_;
  while (!buffer_.empty() && (buffer_.back() == '\n' || buffer_.back() == '\r')) buffer_.pop_back();
  if (buffer_.find('\0') != std::string::npos) fail("NUL byte: binary data, not a text dump");
  line = buffer_;
  return true;
}

std::string_view TextSource::expect(const char* what) {
  std::string_view line;
  if (!next(line)) throw ParseError(fmt::format("{}:{}: file ends; expected {}", path_, line_ + 1, what));
  return line;
}

void TextSource::fail(const std::string& what) const {
  throw ParseError(fmt::format("{}:{}: {}", path_, line_, what));
}

std::size_t TextSource::max_lines(std::size_t min_bytes) const {
  return static_cast<std::size_t>(byte_bound_ / std::max<std::size_t>(min_bytes, 1)) + 1;
}

void split_tokens(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  const std::size_t n = line.size();
  while (i < n) {
    while (i < n && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < n && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
}

double parse_double(const TextSource& src, std::string_view token, std::string_view what) {
  double v = 0.0;
  const char* first = token.data();
  const char* last = first + token.size();
  if (first != last && *first == '+') ++first;  // from_chars refuses a leading '+'
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last || !std::isfinite(v))
    src.fail(fmt::format("`{}` is not a finite number ({})", token, what));
  return v;
}

std::int64_t parse_int(const TextSource& src, std::string_view token, std::string_view what) {
  std::int64_t v = 0;
  const char* first = token.data();
  const char* last = first + token.size();
  if (first != last && *first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last) src.fail(fmt::format("`{}` is not an integer ({})", token, what));
  return v;
}

}  // namespace mm::coarse::io
