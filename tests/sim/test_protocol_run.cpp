// Whole runs of small scenes: the box follows the strain rate, each phase ends at its target,
// mass and particle count are conserved, and the written stress equals the contact list's.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "coarse/io/h5md_reader.hpp"
#include "coarse/trajectory/contact_network.hpp"
#include "csv_rows.hpp"
#include "sim/engine/scene_runner.hpp"
#include "sim/scene/scene.hpp"
#include "../common/temp_path.hpp"

using namespace mm::sim;

namespace {
Scene small_scene(double mu) {
  Scene s;
  s.path = "test";
  s.particles.count = 300;
  s.particles.seed = 5;
  s.contact.kc_over_k = 2.0;
  s.contact.mu_s = s.contact.mu_d = mu;
  s.integration.dt = 0.0037;
  Phase c1;
  c1.kind = PhaseKind::compress;
  c1.to = 0.55;
  c1.duration = 30.0;
  Phase r;
  r.kind = PhaseKind::relax;
  r.duration = 5.0;
  Phase c2 = c1;
  c2.to = 0.7;
  Phase d;
  d.kind = PhaseKind::decompress;
  d.to = 0.6;
  d.strain_rate = 2e-3;
  s.protocol = {c1, r, c2, d};
  s.output.observables_every = 100;
  s.output.snapshots_every = 3000;
  return s;
}
}  // namespace

TEST(ProtocolRun, PhasesReachTheirTargetsAndTheBoxFollowsTheStrainRate) {
  for (double mu : {0.0, 0.5}) {
    const mm::test::TempDir dir("mm_protocol_" + std::to_string(mu));
    const Scene scene = small_scene(mu);
    run_scene(scene, {dir.string(), false, false});
    const auto rows = mm::sim::test::read_csv_rows((dir / "observables.csv").string());
    ASSERT_GT(rows.size(), 10u);
    // last row of each phase: the target volume fraction
    std::map<int, double> last_nu;
    std::map<int, std::vector<std::pair<double, double>>> lengths;
    for (const auto& r : rows) {
      const int ph = std::stoi(r.at("phase"));
      last_nu[ph] = std::stod(r.at("nu"));
      lengths[ph].emplace_back(std::stod(r.at("time")), std::stod(r.at("box_length")));
    }
    EXPECT_NEAR(last_nu[0], 0.55, 1e-9);
    EXPECT_NEAR(last_nu[1], 0.55, 1e-9);
    EXPECT_NEAR(last_nu[2], 0.7, 1e-9);
    EXPECT_NEAR(last_nu[3], 0.6, 1e-9);
    // constant true strain rate: ln L linear in time within a phase
    for (int ph : {0, 2, 3}) {
      const auto& v = lengths[ph];
      const double rate = std::log(v.back().second / v.front().second) / (v.back().first - v.front().first);
      for (const auto& [t, L] : v)
        EXPECT_NEAR(std::log(L / v.front().second), rate * (t - v.front().first), 1e-9);
      if (ph == 3) {
        EXPECT_NEAR(rate, 2e-3, 2e-3 * 1e-3);
      }
    }
    // the trajectory: count, mass, and the stress of the contact list
    const mm::coarse::H5mdReader reader((dir / "trajectory.h5").string());
    ASSERT_GE(reader.frame_count(), 2u);
    const mm::coarse::Snapshot first = reader.read_frame(0);
    const mm::coarse::Snapshot last = reader.read_frame(reader.frame_count() - 1);
    ASSERT_EQ(first.particles.size(), 300u);
    ASSERT_EQ(last.particles.size(), 300u);
    double m0 = 0, m1 = 0;
    for (double m : first.particles.mass) m0 += m;
    for (double m : last.particles.mass) m1 += m;
    EXPECT_DOUBLE_EQ(m0, m1);
    ASSERT_TRUE(last.contacts.has_value());
    Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
    for (std::size_t k = 0; k < last.contacts->size(); ++k)
      sigma += last.contacts->force[k] * last.contacts->branch[k].transpose();
    sigma /= last.box.volume();
    for (std::size_t k = 0; k < last.particles.size(); ++k) {
      const auto& v = last.particles.velocity[k];
      sigma += last.particles.mass[k] * v * v.transpose() / last.box.volume();
    }
    const auto& row = rows.back();
    EXPECT_EQ(std::stoll(row.at("step")), last.step);
    const double p_written = std::stod(row.at("p"));
    EXPECT_NEAR(sigma.trace() / 3.0, p_written, 1e-9 * std::abs(p_written) + 1e-9);
    EXPECT_NEAR(sigma(0, 1), std::stod(row.at("sigma_xy")), 1e-9 * std::abs(p_written) + 1e-9);
    EXPECT_EQ(static_cast<double>(last.contacts->size()), std::stod(row.at("contacts")));
    // The rattler-corrected coordination in the CSV is the k-core of the written contact list.
    std::map<std::int64_t, std::uint32_t> index;
    for (std::size_t k = 0; k < last.particles.size(); ++k)
      index[last.particles.id[k]] = static_cast<std::uint32_t>(k);
    std::vector<std::uint32_t> ci, cj;
    for (std::size_t k = 0; k < last.contacts->size(); ++k) {
      ci.push_back(index.at(last.contacts->id_i[k]));
      cj.push_back(index.at(last.contacts->id_j[k]));
    }
    const auto st = mm::coarse::coordination_stats(last.particles.size(), ci, cj);
    EXPECT_NEAR(st.c_rattler_free, std::stod(row.at("c_rattler_free")), 1e-9);
    EXPECT_NEAR(st.nonrattler_fraction, std::stod(row.at("nonrattler_fraction")), 1e-9);
    EXPECT_NEAR(st.c4_star, std::stod(row.at("c4_star")), 1e-9);
    EXPECT_LE(st.nonrattler_fraction, st.n4_fraction);
    if (st.nonrattler_fraction > 0) {
      EXPECT_GE(st.c_rattler_free, 4.0);
    }
    for (const auto& r : rows)  // every row carries records now
      EXPECT_FALSE(std::isnan(std::stod(r.at("c_rattler_free")))) << "step " << r.at("step");
  }
}

TEST(ProtocolRun, SameSeedSameTrajectoryAndExistingOutputIsNotOverwritten) {
  Scene scene = small_scene(0.5);
  scene.protocol.resize(1);
  scene.protocol[0].duration = 5.0;
  const mm::test::TempDir a("mm_seed_a"), b("mm_seed_b");
  run_scene(scene, {a.string(), false, false});
  run_scene(scene, {b.string(), false, false});
  std::ifstream fa(a / "observables.csv"), fb(b / "observables.csv");
  std::stringstream sa, sb;
  sa << fa.rdbuf();
  sb << fb.rdbuf();
  EXPECT_EQ(sa.str(), sb.str());
  EXPECT_THROW(run_scene(scene, {a.string(), false, false}), std::runtime_error);
}

TEST(ProtocolRun, AContinuedRunStartsFromTheLastFrameOfATrajectory) {
  Scene first = small_scene(0.5);
  first.protocol.resize(1);
  const mm::test::TempDir a("mm_continue_a"), b("mm_continue_b");
  run_scene(first, {a.string(), false, false});
  Scene second = first;
  second.particles.from = (a / "trajectory.h5").string();
  Phase relax;
  relax.kind = PhaseKind::relax;
  relax.duration = 0.0037 * 10;
  second.protocol = {relax};
  run_scene(second, {b.string(), false, false});
  const auto rows = mm::sim::test::read_csv_rows((b / "observables.csv").string());
  ASSERT_FALSE(rows.empty());
  EXPECT_NEAR(std::stod(rows.front().at("nu")), 0.55, 1e-10);  // CSV keeps 12 digits
}

TEST(ProtocolRun, RelaxEndsEarlyOnceTheKineticEnergyIsBelowTheThreshold) {
  Scene scene = small_scene(0.0);
  Phase relax;
  relax.kind = PhaseKind::relax;
  relax.duration = 1000.0;                  // would be 270 000 steps
  relax.until_kinetic_energy_below = 1e30;  // met at the first observation
  scene.protocol = {scene.protocol[0], relax};
  const mm::test::TempDir dir("mm_relax_early");
  const RunSummary s = run_scene(scene, {dir.string(), false, false});
  const long compress_steps = std::lround(30.0 / 0.0037);
  EXPECT_LE(s.steps, compress_steps + 2 * scene.output.observables_every);
  const mm::coarse::H5mdReader reader((dir / "trajectory.h5").string());
  EXPECT_EQ(reader.read_frame(reader.frame_count() - 1).step, s.steps + 1);  // +1: the initial step
}
