#pragma once
// A CLI11 check that refuses nan and inf. CLI11's Range, PositiveNumber and NonNegativeNumber let
// NaN through (every comparison with NaN is false), and a NaN window width or floor rule makes
// the fits' windows empty. CLI11 puts the option's name before the message.
#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <string>

namespace mm::analysis {

inline const CLI::Validator FiniteNumber(
    [](std::string& text) -> std::string {
      double v = 0;
      const char* end = text.data() + text.size();
      const auto [at, ec] = std::from_chars(text.data(), end, v);
      if (ec != std::errc() || at != end) return "`" + text + "` is not a number";
      return std::isfinite(v) ? std::string() : "`" + text + "` is not a finite number";
    },
    "FINITE", "finite");

}  // namespace mm::analysis
