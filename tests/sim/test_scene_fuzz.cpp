// Bounded fuzz run of the scene parser in the default suite: thousands of deterministic mutants of
// every shipped scene (data/scenes/*.toml) either parse or give a SceneError with a message; no
// crash, no other exception, no allocation beyond a 2 GiB address space. A failing mutant is
// left in the temporary directory as scene.toml. The libFuzzer target is scene_fuzzer.cpp.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "tests/fuzz/bounded_run.hpp"
#include "tests/fuzz/fuzz_scene_body.hpp"
#include "tests/fuzz/mutator.hpp"
#include "../common/temp_path.hpp"

namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(SceneFuzz, MutantsOfEveryShippedSceneParseOrGiveASceneError) {
  const std::filesystem::path scenes = std::filesystem::path(MM_SOURCE_DIR) / "data" / "scenes";
  std::vector<std::filesystem::path> seeds;
  for (const auto& e : std::filesystem::directory_iterator(scenes))
    if (e.path().extension() == ".toml") seeds.push_back(e.path());
  std::sort(seeds.begin(), seeds.end());
  ASSERT_GE(seeds.size(), 4u);
  const mm::test::TempDir dir("mm_scene_fuzz");
#ifdef MM_UNDER_ASAN
  const int per_seed = 500;  // toml11 is ~50x slower instrumented; the full count ran clean once
#else
  const int per_seed = 2000;
#endif
  const auto start = std::chrono::steady_clock::now();
  const std::string failure = mm::test::fuzz::run_bounded([&] {
    std::size_t parsed = 0, total = 0;
    for (std::size_t s = 0; s < seeds.size(); ++s) {
      std::string text = slurp(seeds[s]);
      // a `from` file relative to the scene: make it absolute, the mutants live elsewhere
      const std::string rel = "\"../../tests/data/";
      if (const auto at = text.find(rel); at != std::string::npos)
        text.replace(at, rel.size(), "\"" + std::string(MM_SOURCE_DIR) + "/tests/data/");
      mm::test::fuzz::Mutator mutator(20261213 + s, mm::test::fuzz::toml_tokens());
      for (int m = 0; m < per_seed; ++m) {
        const std::string mutant = mutator.mutate(text);
        parsed += mm::sim::fuzz::run_scene_parser(reinterpret_cast<const std::uint8_t*>(mutant.data()),
                                                  mutant.size(), dir.string()).parsed;
        ++total;
      }
    }
    std::cout << "[scene fuzz] " << total << " mutants, " << parsed << " parsed\n";
  }, std::size_t{2} << 30);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "[scene fuzz] " << seeds.size() * per_seed << " mutants in " << seconds << " s ("
            << seeds.size() * per_seed / seconds << " per second)\n";
  EXPECT_EQ(failure, "") << "the failing mutant is " << (dir / "scene.toml")
                         << " (run with MM_KEEP_TEST_FILES=1 to keep it)";
}
