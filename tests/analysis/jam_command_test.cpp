// `micromacro jam` end to end: an observables-style CSV with a full compress / relax / decompress
// protocol goes in, FIT.json comes out with every estimator, each branch with its own phi_J.
#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <random>
#include <sstream>

#include "analysis/jamming/jamming_laws.hpp"
#include "../common/run_command.hpp"

namespace mm::analysis {
namespace {

namespace fs = std::filesystem;

// Compression jams at 0.648, decompression unjams at 0.630 (hysteresis), relax rows between.
void write_observables(const fs::path& path) {
  std::ofstream out(path);
  out << "# synthetic observables for the jam test\n"
         "step,time,phase,phase_kind,nu,p_star,c,c4_star,f0,f1,f2,f3,f4,f5,f6plus\n";
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 1.0);
  int step = 0;
  auto row = [&](int phase, const char* kind, double nu, double phi_j) {
    const double pp[3] = {phi_j, 0.35, -0.4}, pc[4] = {phi_j, 6.0, 7.0, 0.5};
    const bool jammed = nu > phi_j;
    const double p = PressureLaw::value(nu, pp) + g(rng) * (jammed ? 5e-4 : 2e-5);
    const double c4 = (jammed ? CoordinationLaw::value(nu, pc) : 6.0 - 30 * (phi_j - nu)) + 0.02 * g(rng);
    out << fmt::format("{},{},{},{},{:.8f},{:.8g},{:.6f},{:.6f},0.1,0.1,0.1,0.1,0.2,0.2,0.2\n", step,
                       step * 1e-3, phase, kind, nu, p, 0.9 * c4, c4);
    ++step;
  };
  for (int i = 0; i < 5; ++i) row(0, "relax", 0.5, 0.648);
  for (int i = 1; i <= 300; ++i) row(1, "compress", 0.5 + 0.32 * i / 300.0, 0.648);
  for (int i = 0; i < 5; ++i) row(2, "relax", 0.82, 0.630);
  for (int i = 1; i <= 300; ++i) row(3, "decompress", 0.82 - 0.32 * i / 300.0, 0.630);
}

using mm::test::CommandResult;

CommandResult run_jam_program(const std::string& args) {
  return mm::test::run_command(std::string(MM_BINARY) + " jam " + args);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The number after `"key": ` following the estimator `"name": "<name>"` (a minimal JSON probe).
double estimator_value(const std::string& json, const std::string& name, const std::string& key) {
  const auto at = json.find("\"name\": \"" + name + "\"");
  if (at == std::string::npos) return -1;
  const auto k = json.find("\"" + key + "\": ", at);
  return std::stod(json.substr(k + key.size() + 4));
}

class JamCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / fmt::format("mm_jam_test_{}", ::getpid());
    fs::create_directories(dir);
    csv = dir / "observables.csv";
    write_observables(csv);
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path dir, csv;
};

TEST_F(JamCommand, WritesEveryEstimatorForEachBranch) {
  const fs::path fit = dir / "fit.json";
  const CommandResult r = run_jam_program(fmt::format("{} --bootstrap 40 --seed 3 --out {}", csv.string(), fit.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("split by phase_kind"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(pressure fit, "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("phi_J = 0.64"), std::string::npos) << r.output;
  const std::string json = slurp(fit);
  EXPECT_NE(json.find("\"format\": \"micromacro-jam/1\""), std::string::npos);
  EXPECT_NE(json.find("\"branch\": \"compression\""), std::string::npos);
  EXPECT_NE(json.find("\"rows\": 300"), std::string::npos);
  EXPECT_NE(json.find("\"c\": \"c4_star\""), std::string::npos);
  for (const char* name : {"onset", "pressure", "coordination", "joint"}) {
    SCOPED_TRACE(name);
    EXPECT_NEAR(estimator_value(json, name, "phi_J"), 0.648, 0.004);
    EXPECT_GT(estimator_value(json, name, "sigma"), 0.0);
  }
  EXPECT_EQ(estimator_value(json, "joint", "requested"), 40);
  // The file is valid JSON for an independent parser.
  EXPECT_EQ(std::system(fmt::format("python3 -c 'import json,sys; json.load(open(sys.argv[1]))' {}",
                                    fit.string()).c_str()), 0);

  const fs::path down = dir / "down.json";
  const CommandResult d = run_jam_program(fmt::format("{} --branch decompression --method pressure --bootstrap 0 --out {}",
                                csv.string(), down.string()));
  ASSERT_EQ(d.status, 0) << d.output;
  const std::string djson = slurp(down);
  EXPECT_NEAR(estimator_value(djson, "pressure", "phi_J"), 0.630, 0.004);
  EXPECT_EQ(djson.find("\"name\": \"joint\""), std::string::npos);  // only what was asked
}

TEST_F(JamCommand, AnyColumnNamesAndClearErrors) {
  const fs::path fit = dir / "fit.json";
  // --c c selects the other coordination column (0.9 C4* here: the same phi_J).
  const CommandResult r = run_jam_program(fmt::format("{} --c c --method coordination --bootstrap 0 --out {}",
                                csv.string(), fit.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NEAR(estimator_value(slurp(fit), "coordination", "phi_J"), 0.648, 0.004);
  // A plain two-column CSV without phase_kind: the branch comes from the sign of d(nu).
  const fs::path plain = dir / "plain.csv";
  {
    std::ofstream out(plain);
    out << "phi,P\n";
    for (int i = 0; i <= 200; ++i) {
      const double nu = 0.52 + 0.2 * i / 200.0, x = nu / 0.6 - 1;
      out << fmt::format("{},{}\n", nu, x > 0 ? 0.3 * x * (1 + 0.5 * x) + 1e-4 * ((i * 37) % 7 - 3) : 1e-6 * (i % 3));
    }
  }
  const CommandResult p = run_jam_program(fmt::format(
      "{} --phi phi --p P --method pressure --bootstrap 0 --out {}", plain.string(), fit.string()));
  ASSERT_EQ(p.status, 0) << p.output;
  EXPECT_NE(p.output.find("split by d(nu)"), std::string::npos) << p.output;
  EXPECT_NEAR(estimator_value(slurp(fit), "pressure", "phi_J"), 0.6, 0.002);

  const CommandResult bad = run_jam_program(fmt::format("{} --p pressure --out {}", csv.string(), fit.string()));
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("no column `pressure`"), std::string::npos) << bad.output;
}

// Windows that hold too few points for the coordination law (jamming at the top of the data, so
// that the variants starting up to 0.01 higher are nearly empty; a window outside the data; a
// tiny width) make that fit fail with a reason: `jam` used to segfault there. A non-finite
// option value is refused, naming the option.
TEST_F(JamCommand, FewPointWindowsFailTheFitsAndNonFiniteOptionsAreRefused) {
  const fs::path top = dir / "top.csv", fit = dir / "fit.json";
  {
    std::ofstream out(top);
    out << "nu,p_star,c4_star\n";
    const double pp[3] = {0.648, 0.35, -0.4}, pc[4] = {0.648, 6.0, 7.0, 0.5};
    for (int i = 0; i < 400; ++i) {
      const double nu = 0.5 + 0.15 * i / 399.0;
      const double c4 = nu > 0.648 ? CoordinationLaw::value(nu, pc) : 6.0 - 30 * (0.648 - nu);
      out << fmt::format("{:.8f},{:.8g},{:.6f}\n", nu, PressureLaw::value(nu, pp) + 2e-5 * ((i * 37) % 7 - 3), c4);
    }
  }
  for (const std::string& args : {top.string(), top.string() + " --method coordination",
                                 csv.string() + " --window 0.9,0.95", csv.string() + " --window -1,-0.5",
                                 csv.string() + " --window-width 1e-6"}) {
    SCOPED_TRACE(args);
    const CommandResult r = run_jam_program(fmt::format("{} --bootstrap 0 --out {}", args, fit.string()));
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("coordination fit"), std::string::npos) << r.output;
    // Outside the data the fit fails; at the top, its nearly empty variant windows do.
    const std::string failure = args.starts_with(top.string()) ? "holds 0 point(s)" : "coordination fit: FAILED: ";
    EXPECT_NE((slurp(fit) + r.output).find(failure), std::string::npos) << r.output;
  }
  for (const char* option : {"--window-width", "--floor-k", "--floor-fraction"}) {
    const CommandResult r = run_jam_program(fmt::format("{} {} nan --out {}", csv.string(), option, fit.string()));
    EXPECT_NE(r.status, 0) << r.output;
    EXPECT_NE(r.output.find(fmt::format("{}: `nan` is not a finite number", option)), std::string::npos) << r.output;
  }
}

}  // namespace
}  // namespace mm::analysis
