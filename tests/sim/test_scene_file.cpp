// Scene files: the shipped scenes parse, and bad input is refused naming the key and the line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sim/scene/scene.hpp"
#include "sim/scene/toml_table.hpp"
#include "../common/temp_path.hpp"

using namespace mm::sim;

namespace {
std::string write_scene(const std::string& name, const std::string& text) {
  static const mm::test::TempDir dir("mm_scenes");  // removed when the program exits
  const auto path = dir / ("mm_scene_" + name + ".toml");
  std::ofstream(path) << text;
  return path.string();
}

const char* valid = R"([particles]
count = 100
radius_min = 0.5
radius_max = 1.5
density = 2000.0
seed = 3
initial_volume_fraction = 0.3

[contact]
k = 1.5e5
k1_over_k = 0.666
kc_over_k = 1.0
gamma_n = 1000.0

[integration]
dt_over_tc = 0.02

[[protocol]]
kind = "compress"
to = 0.5
duration = 10.0
)";

// The valid scene with more [integration] lines after its dt_over_tc.
std::string with_integration(const std::string& lines) {
  std::string text = valid;
  text.replace(text.find("dt_over_tc = 0.02"), 17, "dt_over_tc = 0.02\n" + lines);
  return text;
}

std::string error_of(const std::string& name, const std::string& text) {
  try {
    read_scene(write_scene(name, text));
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(SceneFile, ShippedScenesParse) {
  for (const char* name : {"paper.toml", "quick.toml", "lammps-bench.toml"}) {
    const std::string path = std::string(MM_SOURCE_DIR) + "/data/scenes/" + name;
    const Scene s = read_scene(path);
    EXPECT_EQ(s.protocol.size(), std::string(name) == "lammps-bench.toml" ? 2u : 4u) << name;
    EXPECT_DOUBLE_EQ(s.contact.k, 1.5e5);
  }
}

TEST(SceneFile, TheSweepOfThePaperParses) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(MM_SOURCE_DIR) + "/data/scenes/sweep")) {
    if (entry.path().extension() != ".toml") continue;
    const Scene s = read_scene(entry.path().string());
    EXPECT_EQ(s.particles.count, 5000);
    EXPECT_TRUE(s.contact.mu_s == 0.0 || s.contact.mu_s == 0.5);
    ++files;
  }
  EXPECT_EQ(files, 12);
}

TEST(SceneFile, ValidSceneGivesItsValuesAndDefaults) {
  const Scene s = read_scene(write_scene("valid", valid));
  EXPECT_EQ(s.particles.count, 100);
  EXPECT_DOUBLE_EQ(s.contact.kc(), 1.5e5);
  EXPECT_DOUBLE_EQ(s.contact.phi_f, 0.05);  // documented default
  EXPECT_FALSE(s.contact.frictional());
  ASSERT_TRUE(s.integration.dt_over_tc.has_value());
  EXPECT_EQ(s.protocol[0].kind, PhaseKind::compress);
}

TEST(SceneFile, UnknownKeyIsRefusedWithItsLine) {
  std::string text = valid;
  text.replace(text.find("gamma_n = 1000.0"), 16, "gamma_n = 1000.0\nstiffnes = 3");
  const std::string e = error_of("unknown", text);
  EXPECT_NE(e.find("unknown key `stiffnes`"), std::string::npos) << e;
  EXPECT_NE(e.find("mm_scene_unknown.toml:14:"), std::string::npos) << e;
}

TEST(SceneFile, ImpossibleValuesAreRefusedWithRangeAndLine) {
  std::string k1 = valid;
  k1.replace(k1.find("k1_over_k = 0.666"), 17, "k1_over_k = 1.5");
  std::string e = error_of("k1", k1);
  EXPECT_NE(e.find("k1_over_k"), std::string::npos) << e;
  EXPECT_NE(e.find("(0, 1]"), std::string::npos) << e;
  EXPECT_NE(e.find("mm_scene_k1.toml:11:"), std::string::npos) << e;

  std::string radius = valid;
  radius.replace(radius.find("radius_min = 0.5"), 16, "radius_min = -0.5");
  e = error_of("radius", radius);
  EXPECT_NE(e.find("radius_min"), std::string::npos) << e;
  EXPECT_NE(e.find("mm_scene_radius.toml:3:"), std::string::npos) << e;

  std::string target = valid;
  target.replace(target.find("to = 0.5"), 8, "to = 1.2");
  e = error_of("target", target);
  EXPECT_NE(e.find("`to`"), std::string::npos) << e;
}

TEST(SceneFile, MissingKeysAndTablesAreNamed) {
  std::string no_density = valid;
  no_density.erase(no_density.find("density = 2000.0"), 17);
  EXPECT_NE(error_of("nodensity", no_density).find("missing key `density`"), std::string::npos);
  std::string no_protocol = valid;
  no_protocol.erase(no_protocol.find("[[protocol]]"));
  EXPECT_NE(error_of("noprotocol", no_protocol).find("missing key `protocol`"), std::string::npos);
  std::string friction = valid;
  friction.replace(friction.find("gamma_n = 1000.0"), 16, "gamma_n = 1000.0\nmu_s = 0.5");
  EXPECT_NE(error_of("nokt", friction).find("missing key `kt_over_k`"), std::string::npos);
}

TEST(SceneFile, SyntaxErrorNamesTheFile) {
  const std::string e = error_of("syntax", "[particles\ncount = 3\n");
  EXPECT_NE(e.find("mm_scene_syntax.toml"), std::string::npos) << e;
}

TEST(SceneFile, ReplicateNeedsAFromFileAndAtLeastOneCopy) {
  std::string without_from = valid;
  without_from.replace(without_from.find("seed = 3"), 8, "seed = 3\nreplicate = 2");
  std::string e = error_of("replicate_nofrom", without_from);
  EXPECT_NE(e.find("`replicate`"), std::string::npos) << e;
  EXPECT_NE(e.find("needs `from`"), std::string::npos) << e;
  EXPECT_NE(e.find("mm_scene_replicate_nofrom.toml:7:"), std::string::npos) << e;

  const std::string data = write_scene("replicate_data", "");  // any existing file will do here
  const std::string with_from = "[particles]\nfrom = \"" + data + "\"\ndensity = 2000.0\nreplicate = 0\n" +
                                std::string(valid).substr(std::string(valid).find("[contact]"));
  e = error_of("replicate_zero", with_from);
  EXPECT_NE(e.find("replicate"), std::string::npos) << e;
  EXPECT_NE(e.find("mm_scene_replicate_zero.toml:4:"), std::string::npos) << e;

  std::string two = with_from;
  two.replace(two.find("replicate = 0"), 13, "replicate = 2");
  EXPECT_EQ(read_scene(write_scene("replicate_two", two)).particles.replicate, 2);
}

TEST(SceneFile, CandidateSkinMustBeAboveTheSkin) {
  const std::string two = with_integration("skin = 0.1\ncandidate_skin = 0.4");
  EXPECT_EQ(read_scene(write_scene("two_level", two)).integration.candidate_skin, 0.4);
  const IntegrationSpec defaults = read_scene(write_scene("defaults", valid)).integration;
  EXPECT_EQ(defaults.skin, 0.1);  // two levels by default: skin + 0.4
  EXPECT_EQ(defaults.candidate_skin, 0.5);
  const std::string wide = with_integration("skin = 0.3");
  EXPECT_DOUBLE_EQ(read_scene(write_scene("wide", wide)).integration.candidate_skin, 0.7);
  const std::string one = with_integration("candidate_skin = 0");
  EXPECT_EQ(read_scene(write_scene("one_level", one)).integration.candidate_skin, 0.0);
  const std::string below = with_integration("skin = 0.3\ncandidate_skin = 0.2");
  const std::string e = error_of("candidate_below", below);
  EXPECT_NE(e.find("candidate_skin"), std::string::npos) << e;
  EXPECT_NE(e.find("must be above skin"), std::string::npos) << e;
  EXPECT_NE(e.find("mm_scene_candidate_below.toml:18:"), std::string::npos) << e;
}

TEST(SceneFile, SortOrderIsRowsOfCellsUnlessMortonIsAsked) {
  EXPECT_EQ(read_scene(write_scene("order_default", valid)).integration.sort_order, SortOrder::cell_rows);
  const std::string morton = with_integration("sort_order = \"morton\"");
  EXPECT_EQ(read_scene(write_scene("order_morton", morton)).integration.sort_order, SortOrder::morton);
  const std::string hilbert = with_integration("sort_order = \"hilbert\"");
  const std::string e = error_of("order_hilbert", hilbert);
  EXPECT_NE(e.find("`sort_order` = \"hilbert\""), std::string::npos) << e;
  EXPECT_NE(e.find("rows, morton"), std::string::npos) << e;
  EXPECT_NE(e.find("mm_scene_order_hilbert.toml:17:"), std::string::npos) << e;
}

// duration / dt beyond the step counter's range once became 1 step (or 0) and the run "succeeded".
TEST(SceneFile, APhaseOfTooManyStepsIsRefusedNamingThePhaseAndTheKey) {
  std::string endless = valid;
  endless.replace(endless.find("duration = 10.0"), 15, "duration = 1e300");
  std::string e = error_of("endless", endless);
  EXPECT_NE(e.find("mm_scene_endless.toml:21:"), std::string::npos) << e;
  EXPECT_NE(e.find("[[protocol]] #1 (compress): `duration`"), std::string::npos) << e;
  EXPECT_NE(e.find("more than the 1e+15 steps"), std::string::npos) << e;

  std::string tiny_dt = valid;  // the same through dt: 10 time units of 1e-300
  tiny_dt.replace(tiny_dt.find("dt_over_tc = 0.02"), 17, "dt = 1e-300");
  e = error_of("tiny_dt", tiny_dt);
  EXPECT_NE(e.find("`duration`"), std::string::npos) << e;
  EXPECT_NE(e.find("dt = 1e-300"), std::string::npos) << e;

  const std::string relax = std::string(valid) + "\n[[protocol]]\nkind = \"relax\"\nduration = 3.5e16\n";
  e = error_of("long_relax", relax);  // 3.5e16 / dt is past the int64 range
  EXPECT_NE(e.find("mm_scene_long_relax.toml:25:"), std::string::npos) << e;
  EXPECT_NE(e.find("[[protocol]] #2 (relax): `duration`"), std::string::npos) << e;

  std::string steps = valid;
  steps.replace(steps.find("to = 0.5\nduration = 10.0"), 24, "box_strain_rate = -1e-6\nsteps = 2000000000000000");
  e = error_of("steps", steps);
  EXPECT_NE(e.find("`steps`"), std::string::npos) << e;
  EXPECT_NE(e.find("mm_scene_steps.toml:21:"), std::string::npos) << e;

  std::string fine = valid;  // long but countable: accepted
  fine.replace(fine.find("duration = 10.0"), 15, "duration = 1e9");
  EXPECT_EQ(read_scene(write_scene("fine", fine)).protocol[0].duration, 1e9);
}
