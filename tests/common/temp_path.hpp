#pragma once
// A temporary path private to this test process: test programs running side by side (ctest -j,
// or two checkouts on one machine) never share files.
#include <filesystem>
#include <string>
#include <unistd.h>

namespace mm::test {

inline std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
}

}  // namespace mm::test
