// `micromacro plot`: a run's three figures; a bad observables.csv stops with one line naming the
// file, line and column, and leaves the figures already there as they were (they used to be
// replaced one by one until the bad column was reached, and the error was a Python traceback).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../common/run_command.hpp"
#include "../common/temp_path.hpp"

namespace fs = std::filesystem;

namespace {

using mm::test::CommandResult;

CommandResult run_plot(const fs::path& csv) {
  return mm::test::run_command(std::string(MM_BINARY) + " plot '" + csv.string() + "'");
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The observables with `edit` applied to each line (1 = the header).
void write_edited(const fs::path& from, const fs::path& to, std::string (*edit)(const std::string&, int)) {
  std::ifstream in(from);
  std::ofstream out(to);
  std::string line;
  for (int k = 1; std::getline(in, line); ++k) out << edit(line, k) << "\n";
}

const char* kFigures[] = {"pressure.png", "coordination.png", "fractions.png"};

}  // namespace

TEST(PlotCommand, BadInputNamesTheColumnAndLeavesTheFiguresAsTheyWere) {
  const mm::test::TempDir dir("mm_plot");
  const fs::path csv = dir.path() / "observables.csv", original = std::string(MM_TEST_DATA) + "/jam/quick_observables.csv";
  fs::copy_file(original, csv);
  const CommandResult good = run_plot(csv);
  ASSERT_EQ(good.status, 0) << good.output;
  std::string before[3];
  for (int f = 0; f < 3; ++f) {
    before[f] = slurp(dir.path() / kFigures[f]);
    EXPECT_EQ(before[f].substr(1, 3), "PNG") << kFigures[f];
  }
  // a non-numeric P* in data line 4 (file line 5)
  write_edited(original, csv, [](const std::string& line, int k) {
    if (k != 5) return line;
    std::string out = line;
    const auto p_star = [&] {  // the 8th field
      std::size_t at = 0;
      for (int c = 0; c < 7; ++c) at = out.find(',', at) + 1;
      return at;
    }();
    return out.replace(p_star, out.find(',', p_star) - p_star, "abc");
  });
  CommandResult bad = run_plot(csv);
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find(csv.string() + ":5: column p_star: 'abc' is not a number"), std::string::npos)
      << bad.output;
  EXPECT_EQ(bad.output.find("Traceback"), std::string::npos) << bad.output;
  EXPECT_EQ(bad.output.find("matplotlib installed"), std::string::npos) << bad.output;
  // a column missing (renamed), in a shorter run: figures drawn before the column is read would differ
  write_edited(original, csv, [](const std::string& line, int k) {
    if (k > 40) return std::string();  // blank lines, which CSV readers skip
    return k == 1 ? std::string(line).replace(line.find(",f5,"), 4, ",g5,") : line;
  });
  bad = run_plot(csv);
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("no column f5"), std::string::npos) << bad.output;
  for (int f = 0; f < 3; ++f) {
    EXPECT_EQ(slurp(dir.path() / kFigures[f]), before[f]) << kFigures[f] << " was replaced by a failed plot";
    EXPECT_FALSE(fs::exists(dir.path() / (std::string(kFigures[f]) + ".part.png")));
  }
}
