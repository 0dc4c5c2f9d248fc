// analysis/scripts/seed_scatter.py, on fit.json files of known phi_J: the mean, sample sd and
// sem over seeds, failed estimators left out and counted, and the difference between two kc/k
// with its sem. The numbers of docs/reproduction.md's seed study come from this script.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <string>

#include "../common/run_command.hpp"
#include "../common/temp_path.hpp"

namespace fs = std::filesystem;

namespace {

void write_fit(const fs::path& run, double pressure, bool joint_ok) {
  fs::create_directories(run);
  std::ofstream(run / "fit.json") << fmt::format(
      R"({{"estimators": [{{"name": "pressure", "status": "ok", "phi_J": {}}},
                         {{"name": "joint", "status": "{}", "phi_J": {}}}]}})",
      pressure, joint_ok ? "ok" : "failed", joint_ok ? "0.5" : "null");
}

TEST(SeedScatter, MeansSpreadsAndDifferencesOverSeeds) {
  const mm::test::TempDir dir("mm_seed_scatter");
  // kc/k = 0: 0.57, 0.58, 0.59 (mean 0.58, sd 0.01); kc/k = 20: 0.56, 0.57, 0.58 (mean 0.57).
  for (int s = 0; s < 3; ++s) {
    write_fit(dir / fmt::format("paper_mu0.5_kc0.0_r10_s{}", 2017 + s), 0.57 + 0.01 * s, s != 1);
    write_fit(dir / fmt::format("paper_mu0.5_kc20.0_r10_s{}", 2017 + s), 0.56 + 0.01 * s, true);
  }
  fs::create_directories(dir / "unrelated");  // not a seed run: ignored
  const std::string script = std::string(MM_SOURCE_DIR) + "/analysis/scripts/seed_scatter.py";
  const auto r = mm::test::run_command(fmt::format("/usr/bin/python3 '{}' '{}'", script, dir.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  const double sem = 0.01 / std::sqrt(3.0);
  EXPECT_NE(r.output.find(fmt::format("| 0.5 | 0 | 10 | scene | pressure | 3 of 3 | 0.5800 | 0.0100 | {:.4f} | 0.5700-0.5900 |", sem)),
            std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| 0.5 | 0 | 10 | scene | joint | 2 of 3 |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(fmt::format("| 0.5 | 10 | scene | pressure | 20 against 0 | -0.0100 | {:.4f} | {:+.1f} |",
                                      std::hypot(sem, sem), -0.01 / std::hypot(sem, sem))),
            std::string::npos) << r.output;
  const auto empty = mm::test::run_command(fmt::format("/usr/bin/python3 '{}' '{}'", script, (dir / "unrelated").string()));
  EXPECT_NE(empty.status, 0);
  EXPECT_NE(empty.output.find("no run folders"), std::string::npos) << empty.output;
}

}  // namespace
