// libFuzzer target for the scene parser (sim/scene). Not part of the CMake build (needs clang
// -fsanitize=fuzzer); build and run as in docs/reliability.md ("Fuzzing"), with data/scenes as seeds.
#include <filesystem>
#include <string>
#include <unistd.h>

#include "tests/fuzz/fuzz_scene_body.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string dir = [] {
    const auto d = std::filesystem::temp_directory_path() / ("mm_scene_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d.string();
  }();
  mm::sim::fuzz::run_scene_parser(data, size, dir);
  return 0;
}
