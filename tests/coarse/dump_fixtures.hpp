#pragma once
// Shared helpers of the dump-reader tests: fixture paths, reference tables, temp files.
#include <Eigen/Core>
#include <array>
#include <cctype>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>
#include "../common/temp_path.hpp"

namespace mm::coarse::test {

inline std::string data(const std::string& rel) { return std::string(MM_TEST_DATA) + "/" + rel; }

// Whitespace tables with `#` comment lines (pressure.txt, stress.txt, smoke.pressure.txt).
inline std::vector<std::vector<double>> read_table(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#' || std::isalpha(static_cast<unsigned char>(line[first]))) continue;
    std::istringstream s(line);
    std::vector<double> row;
    std::string tok;
    while (s >> tok) row.push_back(tok.find("nan") != std::string::npos ? 0.0 : std::stod(tok));
    rows.push_back(row);
  }
  return rows;
}

// LAMMPS order xx yy zz xy xz yz, with LAMMPS's xy = sum l_x f_y = our (1,0) component.
inline std::array<double, 6> lammps_order(const Eigen::Matrix3d& s) {
  return {s(0, 0), s(1, 1), s(2, 2), s(1, 0), s(2, 0), s(2, 1)};
}

// A file in a fresh temp folder, removed with the folder at the end of the test.
struct TempDir {
  mm::test::TempDir folder;
  const std::filesystem::path& dir = folder.path();
  explicit TempDir(const std::string& name) : folder("mm_dumps_" + name) {}
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = (dir / name).string();
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace mm::coarse::test
