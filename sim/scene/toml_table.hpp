#pragma once
// Strict reading of one TOML table of a scene file: every key read is checked against a range,
// every key not read is an error, and every message names the file, the line and the key.

#include <functional>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <toml.hpp>

namespace mm::sim {

struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class TomlTable {
 public:
  // `where` names the table in messages, e.g. "[contact]".
  TomlTable(const toml::value& table, std::string where);

  bool has(const std::string& key) const;
  // Numbers: integers are accepted where floats are expected.
  double number(const std::string& key, std::optional<double> fallback = std::nullopt);
  // The same, checked: lo <= x <= hi (open ends with the _open flags).
  double number_in(const std::string& key, double lo, double hi, std::optional<double> fallback,
                   bool lo_open = false, bool hi_open = false);
  long long integer_in(const std::string& key, long long lo, long long hi,
                       std::optional<long long> fallback = std::nullopt);
  std::string text(const std::string& key, std::optional<std::string> fallback = std::nullopt);
  std::string choice(const std::string& key, const std::vector<std::string>& allowed,
                     std::optional<std::string> fallback = std::nullopt);
  bool boolean(const std::string& key, std::optional<bool> fallback = std::nullopt);
  const toml::value& value(const std::string& key);

  // Throws for the first key that no reader asked for.
  void reject_unknown_keys() const;
  // An error pointing at the line of `key` (or of the table when the key is absent).
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  const toml::value& raw() const { return table_; }
  const std::string& where() const { return where_; }

 private:
  const toml::value& table_;
  std::string where_;
  std::set<std::string> read_;
};

// Scene files are small: bigger or more deeply nested input is refused before toml11 parses it.
inline constexpr std::size_t max_scene_bytes = 1 << 20;
inline constexpr std::size_t max_scene_nesting = 32;

// Parses a scene file, turning toml11's syntax errors (and any other failure) into SceneError.
toml::value parse_toml_file(const std::string& path);
// The same for text already in memory; `name` stands for the file in messages.
toml::value parse_toml_text(const std::string& text, const std::string& name);

}  // namespace mm::sim
