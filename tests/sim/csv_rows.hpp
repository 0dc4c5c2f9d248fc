#pragma once
// Reads a CSV with a header into rows of named strings (tests only; small files).
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace mm::sim::test {

inline std::vector<std::map<std::string, std::string>> read_csv_rows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::map<std::string, std::string> row;
    std::size_t k = 0;
    for (std::string c; std::getline(ls, c, ',') && k < names.size();) row[names[k++]] = c;
    rows.push_back(row);
  }
  return rows;
}

}  // namespace mm::sim::test
