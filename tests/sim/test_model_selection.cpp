// "Model only what the scene requires": a frictionless scene carries no tangential springs and no
// rotation, an elastic one no plastic history; and the contact-curve program writes the law.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim/contact/force_curve.hpp"
#include "sim/engine/initial_packing.hpp"
#include "sim/engine/system.hpp"
#include "sim/scene/contact_section.hpp"
#include "../common/temp_path.hpp"

using namespace mm::sim;

TEST(ModelSelection, FrictionlessScenesCarryNoTangentialStateAndNoRotation) {
  ParticleSpec spec;
  spec.count = 300;
  spec.initial_volume_fraction = 0.5;
  ContactParams frictionless;
  frictionless.mu_s = frictionless.mu_d = 0.0;
  InitialState init = random_packing(spec, frictionless.frictional());
  System s(std::move(init.particles), init.box_length, frictionless, 0.0037, 0.3);
  for (int i = 0; i < 50; ++i) s.step();
  EXPECT_FALSE(s.particles().has_rotation());
  EXPECT_TRUE(s.particles().tx.empty());
  EXPECT_TRUE(s.neighbor_list().xi_x.empty());
  EXPECT_TRUE(s.neighbor_list().sliding.empty());
  EXPECT_GT(s.last_sums().contacts, 0u);

  ContactParams frictional;  // Table 1
  InitialState init2 = random_packing(spec, true);
  System f(std::move(init2.particles), init2.box_length, frictional, 0.0037, 0.3);
  f.step();
  EXPECT_TRUE(f.particles().has_rotation());
  EXPECT_EQ(f.neighbor_list().xi_x.size(), f.neighbor_list().j.size());
}

TEST(ModelSelection, ContactCurveProgramWritesTheHystereticLaw) {
  const mm::test::TempDir dir("mm_contact_curve");
  const std::string out = (dir / "curve.csv").string();
  std::filesystem::remove(out);
  const std::string scene = std::string(MM_SOURCE_DIR) + "/data/scenes/fig1-contact.toml";
  const std::string path = std::string(MM_SOURCE_DIR) + "/data/contact-paths/fig1-path.csv";
  const std::string cmd = std::string(MM_BINARY) + " contact-curve --scene " + scene +
                          " --radii 1.0,0.5 --overlaps " + path + " --out " + out + " --no-plot > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(out);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "delta,force");
  std::vector<double> delta, force;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    double d, f;
    char comma;
    ls >> d >> comma >> f;
    delta.push_back(d);
    force.push_back(f);
  }
  const toml::value v = parse_toml_file(scene);
  const std::vector<double> expected = hysteretic_force_curve(read_contact_section(v.at("contact")), 1.0, 0.5, delta);
  ASSERT_EQ(expected.size(), force.size());
  for (std::size_t i = 0; i < force.size(); ++i) ASSERT_DOUBLE_EQ(force[i], expected[i]) << i;
}

TEST(ModelSelection, ContactCurveProgramRejectsABadOverlapFileNamingTheLine) {
  const mm::test::TempDir dir("mm_contact_curve_bad");
  const std::string bad = (dir / "bad.csv").string();
  std::ofstream(bad) << "delta\n0.01\n0.02x\n";
  const std::string scene = std::string(MM_SOURCE_DIR) + "/data/scenes/fig1-contact.toml";
  const std::string log = (dir / "err.txt").string();
  const std::string cmd = std::string(MM_BINARY) + " contact-curve --scene " + scene +
                          " --radii 1,1 --overlaps " + bad + " --out " + (dir / "o.csv").string() +
                          " --no-plot 2> " + log;
  EXPECT_NE(std::system(cmd.c_str()), 0);
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("bad.csv:3:"), std::string::npos) << text.str();
}

TEST(ModelSelection, EnergyBudgetOffSkipsOnlyTheBookkeeping) {
  // The dissipation sums do not feed back into the dynamics: without them the trajectory is the
  // same bit for bit, and the running total says that it was not counted (NaN).
  ParticleSpec spec;
  spec.count = 400;
  spec.initial_volume_fraction = 0.45;
  ContactParams law;  // Table 1: frictional, plastic
  law.kc_over_k = 5.0;
  std::vector<double> x[2], wz[2];
  double dissipated[2];
  for (int budget = 0; budget < 2; ++budget) {
    InitialState init = random_packing(spec, true);
    System s(std::move(init.particles), init.box_length, law, 0.0037, 0.3);
    s.set_energy_budget(budget == 1);
    s.set_strain_rate(-1e-3);
    for (int i = 0; i < 300; ++i) s.step(i % 100 == 99);
    x[budget] = s.particles().x;
    wz[budget] = s.particles().wz;
    dissipated[budget] = s.dissipated_energy();
  }
  EXPECT_EQ(x[0], x[1]);
  EXPECT_EQ(wz[0], wz[1]);
  EXPECT_TRUE(std::isnan(dissipated[0]));
  EXPECT_GT(dissipated[1], 0.0);
}
