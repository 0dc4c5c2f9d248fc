#pragma once
// Temporary files of the tests. Paths are private to this test process: test programs running
// side by side (ctest -j, or two checkouts on one machine) never share files. A TempDir is
// removed with everything in it when it goes out of scope, so a run of the suite leaves nothing
// behind in /tmp (it used to leave ~50 MB per run); set MM_KEEP_TEST_FILES=1 to keep them for a
// post-mortem.
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <unistd.h>

namespace mm::test {

inline std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
}

inline bool keep_test_files() {
  const char* keep = std::getenv("MM_KEEP_TEST_FILES");
  return keep != nullptr && *keep != '\0' && std::string(keep) != "0";
}

// A fresh, empty folder (whatever an earlier process of the same pid left is removed first).
class TempDir {
 public:
  explicit TempDir(const std::string& name) : path_(temp_path(name)), owner_(::getpid()) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    // A forked child that exits runs this too: only the process that made the folder removes it.
    if (keep_test_files() || ::getpid() != owner_) return;
    std::error_code ec;  // never throw from a destructor; a leftover folder is not a failure
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string string() const { return path_.string(); }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  operator const std::filesystem::path&() const { return path_; }  // NOLINT: reads as a path

 private:
  std::filesystem::path path_;
  pid_t owner_;
};

}  // namespace mm::test
