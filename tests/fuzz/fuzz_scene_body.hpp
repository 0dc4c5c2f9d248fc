#pragma once
// One fuzz input through the scene parser (sim/scene), read from a file as `micromacro run` does
// (read_scene -> parse_toml_file -> parse_toml_text -> the table readers). The only acceptable failure is a SceneError with a message; anything else --
// a crash, a bad_alloc, another exception -- escapes and is a bug. Used by the libFuzzer target
// (scene_fuzzer.cpp) and by the bounded run in tests/sim/test_scene_fuzz.cpp.
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>

#include "sim/scene/scene.hpp"
#include "sim/scene/toml_table.hpp"

namespace mm::sim::fuzz {

struct SceneFuzzOutcome {
  bool parsed = false;
};

// `dir` must exist; the input is written to dir/scene.toml (relative `from` paths resolve there).
inline SceneFuzzOutcome run_scene_parser(const std::uint8_t* bytes, std::size_t size, const std::string& dir) {
  const std::string path = dir + "/scene.toml";
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes), static_cast<std::streamsize>(size));
  SceneFuzzOutcome out;
  try {
    read_scene(path);
    out.parsed = true;
  } catch (const SceneError& e) {
    if (std::string(e.what()).empty()) throw std::logic_error("SceneError without a message");
  }
  return out;
}

}  // namespace mm::sim::fuzz
