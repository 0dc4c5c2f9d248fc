// A `from` file (LAMMPS data or one of our trajectories) is checked when the initial state is
// read: a bad radius or mass, a repeated id, a damaged HDF5 file, a header that miscounts the
// atoms or a triclinic box is refused naming the file (and the line), before the run writes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <hdf5.h>
#include <string>
#include <vector>

#include "sim/engine/initial_packing.hpp"
#include "sim/engine/scene_runner.hpp"
#include "../common/temp_path.hpp"

using namespace mm::sim;

namespace {
constexpr int kCount = 100;  // particles of the trajectories made here

const mm::test::TempDir& folder() {
  static const mm::test::TempDir dir("mm_from_file");
  return dir;
}

// A cubic box of side 20 with `atoms` in its header and one atom line per entry of `lines`
// ("id type diameter density x y z"): without `box_extra` (a header line) the first is line 11.
std::string data_file(const std::string& name, long long atoms, const std::vector<std::string>& lines,
                      const std::string& box_extra = "") {
  const auto path = folder() / (name + ".data");
  std::ofstream out(path);
  out << "test\n\n" << atoms << " atoms\n1 atom types\n0 20 xlo xhi\n0 20 ylo yhi\n0 20 zlo zhi\n"
      << box_extra << "\nAtoms # sphere\n\n";
  for (const auto& l : lines) out << l << "\n";
  return path.string();
}

// n atoms on a line along x, ids 1..n, diameter 1.
std::vector<std::string> atom_lines(int n) {
  std::vector<std::string> lines;
  for (int i = 1; i <= n; ++i) lines.push_back(std::to_string(i) + " 1 1.0 2000 " + std::to_string(i) + " 5 5");
  return lines;
}

std::string error_of(const std::string& path) {
  try {
    read_initial_state(path, false);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// A short run's trajectory, whose fixed per-particle dataset `name` is then overwritten.
std::string trajectory(const std::string& name) {
  Scene scene;
  scene.path = name;
  scene.particles.count = kCount;
  scene.integration.dt = 0.0037;
  Phase relax;
  relax.duration = 0.0037 * 2;
  scene.protocol = {relax};
  const auto dir = folder() / name;
  run_scene(scene, {dir.string(), false, false});
  return (dir / "trajectory.h5").string();
}

template <class T>
void overwrite(const std::string& path, const std::string& dataset, hid_t type, const std::vector<T>& values) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, ("/particles/all/" + dataset).c_str(), H5P_DEFAULT);
  ASSERT_GE(d, 0);
  EXPECT_GE(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  H5Dclose(d);
  H5Fclose(f);
}

bool has(const std::string& message, const std::string& part) { return message.find(part) != std::string::npos; }
}  // namespace

TEST(FromFile, ALammpsAtomWithABadDiameterOrDensityIsRefusedNamingItsLine) {
  auto lines = atom_lines(5);
  lines[2] = "3 1 1e300 2000 3 5 5";  // a mass of inf: was accepted
  std::string e = error_of(data_file("huge", 5, lines));
  EXPECT_TRUE(has(e, "huge.data:13: atom id 3: diameter 1e+300")) << e;
  EXPECT_TRUE(has(e, "positive and finite")) << e;
  lines[2] = "3 1 1.0 -2000 3 5 5";
  e = error_of(data_file("negative", 5, lines));
  EXPECT_TRUE(has(e, "negative.data:13: atom id 3")) << e;
}

TEST(FromFile, ATrajectoryWithABadRadiusOrMassIsRefusedNamingTheParticle) {
  const std::string path = trajectory("bad_radius");
  std::vector<double> radius(kCount, 0.7);
  radius[4] = -0.5;
  overwrite(path, "radius", H5T_NATIVE_DOUBLE, radius);
  std::string e = error_of(path);
  // the H5MD reader refuses it, for every reader of trajectories (coarse/io/h5md_reader.cpp)
  EXPECT_TRUE(has(e, path + ": /particles/all/radius frame")) << e;
  EXPECT_TRUE(has(e, "particle 5 has radius -0.5")) << e;
  radius[4] = 0.7;
  overwrite(path, "radius", H5T_NATIVE_DOUBLE, radius);
  std::vector<double> mass(kCount, 1.0);
  mass[7] = std::numeric_limits<double>::quiet_NaN();
  overwrite(path, "mass", H5T_NATIVE_DOUBLE, mass);
  e = error_of(path);
  EXPECT_TRUE(has(e, "particle 8 has mass nan")) << e;
}

TEST(FromFile, RepeatedIdsAreRefusedNamingTheInputFile) {
  auto lines = atom_lines(5);
  lines[3] = "2 1 1.0 2000 4 5 5";
  const std::string e = error_of(data_file("dup", 5, lines));
  EXPECT_TRUE(has(e, "dup.data:14: atom id 2 again (first at line 12)")) << e;

  const std::string path = trajectory("dup_ids");
  std::vector<std::int64_t> ids(kCount);
  for (int i = 0; i < kCount; ++i) ids[i] = i + 1;
  ids[9] = 3;
  overwrite(path, "id", H5T_NATIVE_INT64, ids);
  const std::string h = error_of(path);
  EXPECT_TRUE(has(h, path + ": /particles/all/id: particle id 3 appears twice")) << h;
}

TEST(FromFile, ADamagedHdf5FileIsReportedAsSuchNotAsABadDataFile) {
  const std::string path = trajectory("cut");
  const auto size = std::filesystem::file_size(path);
  for (const std::uintmax_t keep : {std::uintmax_t{1024}, size / 2}) {
    const auto cut = folder() / ("cut_" + std::to_string(keep) + ".bin");  // the signature, no .h5 name
    std::filesystem::copy_file(path, cut);
    std::filesystem::resize_file(cut, keep);
    const std::string e = error_of(cut.string());
    EXPECT_TRUE(has(e, cut.string() + ": not a readable HDF5 file (truncated or corrupt?)")) << e;
  }
  const auto named = folder() / "text.h5";  // by its name alone
  std::ofstream(named) << "not hdf5 at all\n";
  const std::string e = error_of(named.string());
  EXPECT_TRUE(has(e, named.string() + ": not a readable HDF5 file (truncated or corrupt?)")) << e;
  // A LAMMPS data file named like HDF5 is read as what it is.
  const auto misnamed = folder() / "init.h5";
  std::filesystem::copy_file(data_file("misnamed", 5, atom_lines(5)), misnamed);
  EXPECT_EQ(error_of(misnamed.string()), "");
}

TEST(FromFile, AHeaderThatMiscountsTheAtomsIsRefused) {
  std::string e = error_of(data_file("fewer", 4, atom_lines(5)));  // the fifth was dropped
  EXPECT_TRUE(has(e, "fewer.data:15: more atom lines than the `4 atoms` of line 3")) << e;
  const std::string more = data_file("more", 7, atom_lines(5));
  std::ofstream(more, std::ios::app) << "\nVelocities\n\n1 0 0 0\n";
  e = error_of(more);
  EXPECT_TRUE(has(e, "more.data:17: the Atoms section ends after 5 of the `7 atoms` of line 3")) << e;
  EXPECT_EQ(error_of(data_file("exact", 5, atom_lines(5))), "");
  const std::string followed = data_file("followed", 5, atom_lines(5));
  std::ofstream(followed, std::ios::app) << "\nVelocities\n\n1 0 0 0\n";
  EXPECT_EQ(error_of(followed), "");
}

TEST(FromFile, ATriclinicBoxIsRefused) {
  const std::string e = error_of(data_file("tilted", 5, atom_lines(5), "0.0 0.0 0.0 xy xz yz\n"));
  EXPECT_TRUE(has(e, "tilted.data:8: a triclinic box")) << e;
  EXPECT_TRUE(has(e, "periodic cube")) << e;
}
