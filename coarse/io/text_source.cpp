#include "coarse/io/text_source.hpp"

#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cstring>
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

bool TextSource::fill() {
  if (eof_) return false;
  gzFile f = static_cast<gzFile>(file_);
  if (chunk_.empty()) chunk_.resize(1u << 16);
  const int got = gzread(f, chunk_.data(), static_cast<unsigned>(chunk_.size()));
  if (got < 0) {
    int err = Z_OK;
    const char* msg = gzerror(f, &err);
    throw ParseError(fmt::format("{}:{}: read error after this line ({})", path_, line_, msg));
  }
  chunk_pos_ = 0;
  chunk_end_ = static_cast<std::size_t>(got);
  if (got == 0) {
    int err = Z_OK;
    const char* msg = gzerror(f, &err);  // a truncated gzip stream ends with an error, not EOF
    if (err != Z_OK && err != Z_STREAM_END)
      throw ParseError(fmt::format("{}:{}: read error after this line ({})", path_, line_, msg));
    eof_ = true;
    return false;
  }
  return true;
}

bool TextSource::next(std::string_view& line) {
  buffer_.clear();
  bool got = false;
  for (;;) {
    if (chunk_pos_ == chunk_end_ && !fill()) break;
    got = true;
    const char* begin = chunk_.data() + chunk_pos_;
    const char* end = chunk_.data() + chunk_end_;
    const char* nl = static_cast<const char*>(std::memchr(begin, '\n', static_cast<std::size_t>(end - begin)));
    const char* stop = nl ? nl : end;
    buffer_.append(begin, static_cast<std::size_t>(stop - begin));
    chunk_pos_ = static_cast<std::size_t>(stop - chunk_.data()) + (nl ? 1 : 0);
    if (buffer_.size() > kMaxLineBytes) {
      ++line_;
      fail("line longer than 1 MiB: not a text dump");
    }
    if (nl) break;
  }
  if (!got) return false;
  ++line_;
  while (!buffer_.empty() && buffer_.back() == '\r') buffer_.pop_back();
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
