#include "sim/scene/toml_table.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <fmt/format.h>

namespace mm::sim {

namespace {
// "FILE:LINE: message", then toml11's excerpt of the offending line.
std::string located(const std::string& message, const toml::value& at, const std::string& note) {
  const toml::source_location loc = at.location();
  return fmt::format("{}:{}: {}\n{}", loc.file_name(), loc.line(), message,
                     toml::format_error(message, at, note));
}
}  // namespace

TomlTable::TomlTable(const toml::value& table, std::string where)
    : table_(table), where_(std::move(where)) {
  if (!table_.is_table())
    throw SceneError(located(fmt::format("{} must be a table", where_), table_,
                             "expected a table here"));
}

bool TomlTable::has(const std::string& key) const { return table_.contains(key); }

const toml::value& TomlTable::value(const std::string& key) {
  if (!has(key)) fail(key, fmt::format("missing key `{}` in {}", key, where_));
  read_.insert(key);
  return table_.at(key);
}

void TomlTable::fail(const std::string& key, const std::string& message) const {
  if (has(key)) throw SceneError(located(message, table_.at(key), "this key"));
  throw SceneError(located(message, table_, "in this table"));
}

double TomlTable::number(const std::string& key, std::optional<double> fallback) {
  if (!has(key)) {
    if (fallback) return *fallback;
    fail(key, fmt::format("missing key `{}` in {}", key, where_));
  }
  const toml::value& v = value(key);
  double x = 0.0;
  if (v.is_floating()) x = v.as_floating();
  else if (v.is_integer()) x = static_cast<double>(v.as_integer());
  else fail(key, fmt::format("`{}` in {} must be a number", key, where_));
  if (!std::isfinite(x)) fail(key, fmt::format("`{}` in {} must be finite", key, where_));
  return x;
}

double TomlTable::number_in(const std::string& key, double lo, double hi,
                            std::optional<double> fallback, bool lo_open, bool hi_open) {
  const double x = number(key, fallback);
  const bool below = lo_open ? !(x > lo) : !(x >= lo);
  const bool above = hi_open ? !(x < hi) : !(x <= hi);
  if (below || above)
    fail(key, fmt::format("`{}` = {} in {} is out of range: accepted {}{}, {}{}", key, x, where_,
                          lo_open ? "(" : "[", lo, hi, hi_open ? ")" : "]"));
  return x;
}

long long TomlTable::integer_in(const std::string& key, long long lo, long long hi,
                                std::optional<long long> fallback) {
  if (!has(key)) {
    if (fallback) return *fallback;
    fail(key, fmt::format("missing key `{}` in {}", key, where_));
  }
  const toml::value& v = value(key);
  if (!v.is_integer()) fail(key, fmt::format("`{}` in {} must be an integer", key, where_));
  const long long x = v.as_integer();
  if (x < lo || x > hi)
    fail(key, fmt::format("`{}` = {} in {} is out of range: accepted [{}, {}]", key, x, where_, lo, hi));
  return x;
}

std::string TomlTable::text(const std::string& key, std::optional<std::string> fallback) {
  if (!has(key)) {
    if (fallback) return *fallback;
    fail(key, fmt::format("missing key `{}` in {}", key, where_));
  }
  const toml::value& v = value(key);
  if (!v.is_string()) fail(key, fmt::format("`{}` in {} must be a string", key, where_));
  return v.as_string().str;
}

std::string TomlTable::choice(const std::string& key, const std::vector<std::string>& allowed,
                              std::optional<std::string> fallback) {
  const std::string s = text(key, fallback);
  for (const auto& a : allowed)
    if (s == a) return s;
  fail(key, fmt::format("`{}` = \"{}\" in {} is not one of: {}", key, s, where_,
                        fmt::join(allowed, ", ")));
}

bool TomlTable::boolean(const std::string& key, std::optional<bool> fallback) {
  if (!has(key)) {
    if (fallback) return *fallback;
    fail(key, fmt::format("missing key `{}` in {}", key, where_));
  }
  const toml::value& v = value(key);
  if (!v.is_boolean()) fail(key, fmt::format("`{}` in {} must be true or false", key, where_));
  return v.as_boolean();
}

void TomlTable::reject_unknown_keys() const {
  for (const auto& [key, v] : table_.as_table())
    if (!read_.count(key))
      throw SceneError(located(fmt::format("unknown key `{}` in {}", key, where_), v,
                               "not a key of this table"));
}

namespace {
// toml11 parses arrays and inline tables recursively: a hostile "a = [[[[..." would overflow the
// stack. Depth of [ and { outside strings and comments, counted before toml11 sees the text.
std::size_t bracket_depth(const std::string& text) {
  std::size_t depth = 0, deepest = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '#') {
      while (i < text.size() && text[i] != '\n') ++i;
    } else if (c == '"' || c == '\'') {
      const bool triple = text.compare(i, 3, std::string(3, c)) == 0;
      const std::string close = triple ? std::string(3, c) : std::string(1, c);
      i += close.size();
      while (i < text.size() && text.compare(i, close.size(), close) != 0) {
        if (c == '"' && text[i] == '\\') ++i;  // escape in a basic string
        else if (!triple && text[i] == '\n') break;
        ++i;
      }
      i += close.size() - 1;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}
}  // namespace

toml::value parse_toml_text(const std::string& text, const std::string& name) {
  if (text.size() > max_scene_bytes)
    throw SceneError(fmt::format("scene file {}: {} bytes, more than a scene file may have ({})", name,
                                 text.size(), max_scene_bytes));
  if (bracket_depth(text) > max_scene_nesting)
    throw SceneError(fmt::format("scene file {}: arrays or tables nested deeper than {}", name,
                                 max_scene_nesting));
  try {
    std::istringstream in(text);
    return toml::parse(in, name);
  } catch (const toml::syntax_error& e) {
    throw SceneError(fmt::format("scene file {}: syntax error:\n{}", name, e.what()));
  } catch (const toml::exception& e) {  // toml11's other errors (types, internal checks)
    throw SceneError(fmt::format("scene file {}: {}", name, e.what()));
  } catch (const std::runtime_error& e) {
    throw SceneError(fmt::format("scene file {}: {}", name, e.what()));
  }
}

toml::value parse_toml_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(fmt::format("scene file {}: cannot open", path));
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw SceneError(fmt::format("scene file {}: cannot read", path));
  if (static_cast<std::size_t>(size) > max_scene_bytes)
    throw SceneError(fmt::format("scene file {}: {} bytes, more than a scene file may have ({})", path,
                                 size, max_scene_bytes));
  in.seekg(0);
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), size);
  if (!in) throw SceneError(fmt::format("scene file {}: cannot read", path));
  return parse_toml_text(text, path);
}

}  // namespace mm::sim
