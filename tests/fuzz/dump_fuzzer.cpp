// libFuzzer target for every dump text parser (LAMMPS/LIGGGHTS dump custom and local, MercuryDPM
// .data/.fstat/.restart). Not part of the CMake build (needs clang -fsanitize=fuzzer); build and
// run as in docs/dump-formats.md ("Fuzzing"), with tests/data/{lammps,liggghts,mercurydpm} as seeds.
#include <filesystem>
#include <string>
#include <unistd.h>

#include "tests/fuzz/fuzz_dump_body.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string dir = [] {
    const auto d = std::filesystem::temp_directory_path() / ("mm_dump_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d.string();
  }();
  mm::coarse::fuzz::run_dump_parsers(data, size, dir);
  return 0;
}
