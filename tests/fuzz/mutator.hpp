#pragma once
// A deterministic mutation fuzzer for text formats, for the bounded fuzz runs of the default test
// suite (no libFuzzer needed): seeded, so a failing mutant is reproduced by its seed and index.
// Mutations: bit flips, byte replacements, insertions of format tokens (TOML brackets, quotes,
// keys, NaN/inf, huge numbers, dump headers), deletions, truncations, duplicated and swapped lines
// (duplicated keys, repeated tables), numbers replaced by extreme values, deep nesting, long runs.
#include <cctype>
#include <cstdint>
#include <iterator>
#include <random>
#include <string>
#include <vector>

namespace mm::test::fuzz {

inline const std::vector<std::string>& toml_tokens() {
  static const std::vector<std::string> t = {
      "[", "]", "{", "}", "=", ",", ".", "\"", "'", "\"\"\"", "'''", "#", "\n", "\r\n", "\t", "\\",
      "\\u0000", "\\U0010FFFF", "\xff\xfe", "\xc3\x28", "[[protocol]]\n", "[contact]\n", "[particles]\n",
      "[integration]\n", "[output]\n", "kind = \"relax\"\n", "duration = 1\n", "k = 1e5\n", "dt = 0.1\n",
      "count = 3\n", "from = \"x\"\n", "a.b.c = 1\n", "x = {y = [1, {z = 2}]}\n", "inf", "-inf", "+inf",
      "nan", "-nan", "1e308", "1e309", "-1e400", "4.9e-324", "0x7fffffffffffffff", "-9223372036854775808",
      "99999999999999999999999", "0o777", "0b101", "1_000", "true", "false", "1979-05-27T07:32:00Z",
      "07:32:00", "1979-05-27", "\"\\\"\"", "[]", "{}", "[[]]", "= =", "key", "0.", ".5", "1e", "--1"};
  return t;
}

inline const std::vector<std::string>& dump_tokens() {
  static const std::vector<std::string> t = {
      "ITEM: TIMESTEP\n", "ITEM: NUMBER OF ATOMS\n", "ITEM: BOX BOUNDS pp pp pp\n",
      "ITEM: BOX BOUNDS xy xz yz pp pp pp\n", "ITEM: ATOMS id type x y z radius\n",
      "ITEM: ENTRIES c_1[1] c_1[2] c_1[3]\n", "ITEM: NUMBER OF ENTRIES\n", "\n", " ", "\t", "#", "-",
      "nan", "inf", "-inf", "1e308", "1e-320", "18446744073709551615", "-9223372036854775808",
      "4294967296", "2147483648", "0", "-1", "1e9", "1e18", "0x10", "MercuryDPM", "Particles 1000000000\n",
      "BaseParticle id 0 indSpecies 0 position 0 0 0\n", "\0", "\r", "\xff"};
  return t;
}

class Mutator {
 public:
  Mutator(std::uint64_t seed, const std::vector<std::string>& tokens) : rng_(seed), tokens_(tokens) {}

  std::string mutate(const std::string& seed_text) {
    std::string s = seed_text;
    const int edits = 1 + static_cast<int>(below(6));
    for (int e = 0; e < edits; ++e) edit(s);
    return s;
  }

 private:
  std::uint64_t below(std::uint64_t n) { return n ? rng_() % n : 0; }
  std::size_t where(const std::string& s) { return static_cast<std::size_t>(below(s.size() + 1)); }
  const std::string& token() { return tokens_[below(tokens_.size())]; }

  // [begin, end) of the line containing position at
  static std::pair<std::size_t, std::size_t> line_at(const std::string& s, std::size_t at) {
    const std::size_t b = at == 0 ? 0 : s.rfind('\n', at - 1);
    const std::size_t begin = b == std::string::npos ? 0 : (at == 0 ? 0 : b + 1);
    const std::size_t e = s.find('\n', at);
    return {begin, e == std::string::npos ? s.size() : e + 1};
  }

  void edit(std::string& s) {
    const std::size_t at = where(s);
    switch (below(11)) {
      case 0:  // flip one bit
        if (!s.empty()) s[at % s.size()] ^= static_cast<char>(1u << below(8));
        break;
      case 1:  // replace a byte by one of a token
        if (!s.empty()) s[at % s.size()] = token().empty() ? ' ' : token()[0];
        break;
      case 2: case 3:  // insert a token
        s.insert(at, token());
        break;
      case 4:  // delete a run
        s.erase(at, 1 + below(32));
        break;
      case 5:  // truncate
        s.resize(at);
        break;
      case 6: {  // duplicate a line (duplicated keys, repeated tables)
        const auto [b, e] = line_at(s, at);
        s.insert(e, s.substr(b, e - b));
        break;
      }
      case 7: {  // swap a line with another
        const auto [b1, e1] = line_at(s, at);
        const std::string first = s.substr(b1, e1 - b1);
        s.erase(b1, e1 - b1);
        s.insert(where(s), first);
        break;
      }
      case 8: {  // the next number becomes an extreme value
        static const char* extremes[] = {"1e308", "-1e308", "1e999", "nan", "inf", "-inf", "0", "-0",
                                         "9223372036854775807", "-9223372036854775809", "4.9e-324",
                                         "1e-400", "18446744073709551616", "2147483648"};
        const std::size_t d = s.find_first_of("0123456789", at);
        if (d == std::string::npos) break;
        std::size_t e = d;
        while (e < s.size() && (std::isalnum(static_cast<unsigned char>(s[e])) || s[e] == '.' || s[e] == '-' || s[e] == '+')) ++e;
        s.replace(d, e - d, extremes[below(std::size(extremes))]);
        break;
      }
      case 9: {  // deep nesting, balanced or not
        const std::size_t depth = 1 + below(below(2) ? 40 : 20000);
        const char* open[] = {"[", "{a=", "[{a=["};
        const char* close[] = {"]", "}", "]}]"};
        const std::size_t kind = below(3);
        std::string nest = "n = ";
        for (std::size_t i = 0; i < depth; ++i) nest += open[kind];
        if (below(2))
          for (std::size_t i = 0; i < depth; ++i) nest += close[kind];
        s.insert(at, nest + "\n");
        break;
      }
      case 10:  // a long run of one character (long keys, strings, numbers)
        s.insert(at, std::string(1 + below(4096), "a9\"'[ .#"[below(8)]));
        break;
    }
  }

  std::mt19937_64 rng_;
  const std::vector<std::string>& tokens_;
};

}  // namespace mm::test::fuzz
