// Reading CSV tables of named columns, and the errors a bad file gets.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "analysis/curves/branches.hpp"
#include "analysis/curves/csv_table.hpp"
#include "../common/temp_path.hpp"

namespace mm::analysis {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const CsvError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CsvTable, ReadsNumericAndTextColumnsSkippingComments) {
  const CsvTable t = CsvTable::parse(
      "# written by a test\n\nstep, nu ,phase_kind,p_star\r\n0,0.5,relax,1e-6\r\n"
      "# mid-file comment\n1, 0.51 ,compress,+2.5E-3\n2,0.52,compress,nan\n",
      "obs.csv");
  EXPECT_EQ(t.rows(), 3u);
  EXPECT_EQ(t.names(), (std::vector<std::string>{"step", "nu", "phase_kind", "p_star"}));
  EXPECT_TRUE(t.is_numeric("nu"));
  EXPECT_FALSE(t.is_numeric("phase_kind"));
  EXPECT_EQ(t.numbers("nu"), (std::vector<double>{0.5, 0.51, 0.52}));
  EXPECT_DOUBLE_EQ(t.numbers("p_star")[1], 2.5e-3);
  EXPECT_TRUE(std::isnan(t.numbers("p_star")[2]));
  EXPECT_EQ(t.text("phase_kind"), (std::vector<std::string>{"relax", "compress", "compress"}));
  EXPECT_EQ(t.line_of_row(1), 6);
}

TEST(CsvTable, MissingColumnIsNamed) {
  const CsvTable t = CsvTable::parse("nu,p_star\n0.5,0\n", "obs.csv");
  const std::string msg = error_of([&] { t.numbers("c4_star"); });
  EXPECT_NE(msg.find("obs.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("`c4_star`"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nu, p_star"), std::string::npos) << msg;
}

TEST(CsvTable, BadNumberNamesFileLineAndColumn) {
  const CsvTable t = CsvTable::parse("# c\nnu,p_star\n0.5,0\n0.6,0.1x\n", "obs.csv");
  EXPECT_EQ(error_of([&] { t.numbers("p_star"); }), "obs.csv:4: column `p_star`: `0.1x` is not a number");
  EXPECT_EQ(t.numbers("nu").size(), 2u);  // other columns stay usable
}

TEST(CsvTable, RaggedRowsAndBadHeadersAreRefused) {
  EXPECT_EQ(error_of([] { CsvTable::parse("a,b\n1,2\n3\n", "f.csv"); }),
            "f.csv:3: 1 fields, but the header names 2 columns");
  EXPECT_EQ(error_of([] { CsvTable::parse("a,b\n1,2,3\n", "f.csv"); }),
            "f.csv:2: 3 fields, but the header names 2 columns");
  EXPECT_NE(error_of([] { CsvTable::parse("a,a\n1,2\n", "f.csv"); }).find("twice"), std::string::npos);
  EXPECT_NE(error_of([] { CsvTable::parse("a,,b\n", "f.csv"); }).find("f.csv:1: empty"), std::string::npos);
  EXPECT_NE(error_of([] { CsvTable::parse("# only a comment\n", "f.csv"); }).find("no header"),
            std::string::npos);
}

TEST(CsvTable, FileReadingIsBounded) {
  const auto path = mm::test::temp_path("mm_csv_table_test.csv");
  {
    std::ofstream out(path);
    out << "nu,p\n0.5,0\n0.6,1\n";
  }
  EXPECT_EQ(CsvTable::read(path.string()).rows(), 2u);
  EXPECT_NE(error_of([&] { CsvTable::read(path.string(), 10); }).find("more than the 10 bytes"),
            std::string::npos);
  std::filesystem::remove(path);
  EXPECT_NE(error_of([&] { CsvTable::read(path.string()); }).find("cannot read"), std::string::npos);
}

TEST(Branches, SplitByPhaseKind) {
  const CsvTable t = CsvTable::parse(
      "phase,phase_kind,nu\n0,relax,0.5\n1,compress,0.6\n1,compress,0.7\n2,relax,0.7\n"
      "3,decompress,0.6\n3,decompress,0.5\n",
      "obs.csv");
  const BranchSplit s = split_branches(t);
  EXPECT_EQ(s.method, "phase_kind");
  EXPECT_EQ(s.compression, (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ(s.decompression, (std::vector<std::size_t>{4, 5}));
}

TEST(Branches, SplitBySignOfDnuLeavesRelaxRowsOut) {
  // up, up, constant (relax), down, down, up again (a second cycle)
  const std::vector<double> nu{0.50, 0.52, 0.54, 0.54, 0.53, 0.52, 0.55};
  const BranchSplit s = split_by_direction(nu);
  EXPECT_EQ(s.method, "d(nu)");
  EXPECT_EQ(s.compression, (std::vector<std::size_t>{0, 1, 2, 6}));
  EXPECT_EQ(s.decompression, (std::vector<std::size_t>{4, 5}));
  EXPECT_EQ(contiguous_runs(s.compression).size(), 2u);
  // Without a phase_kind column the table is split by d(nu).
  const CsvTable t = CsvTable::parse("nu\n0.5\n0.6\n0.5\n", "x.csv");
  EXPECT_EQ(split_branches(t).method, "d(nu)");
  EXPECT_EQ(parse_branch("decompression"), Branch::decompression);
  EXPECT_THROW(parse_branch("up"), std::invalid_argument);
}

}  // namespace
}  // namespace mm::analysis
