// `micromacro cg` end to end: a trajectory written by our H5MD writer, the real program, and the
// fields read back from fields.h5 with the HDF5 C API (conservation and box average over the
// time-averaged frames), the .xdmf pointing at datasets that exist, profiles as CSV, clear errors.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstdlib>
#include <fmt/format.h>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "cg_test_packing.hpp"
#include "coarse/fields/box_average.hpp"
#include "coarse/io/h5md_writer.hpp"
#include "coarse/io/trajectory_reader.hpp"
#include "h5md_test_util.hpp"

using namespace mm::coarse;

namespace {

std::vector<double> read_dataset(const std::string& file, const std::string& name) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << file;
  const hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  EXPECT_GE(d, 0) << name;
  const hid_t s = H5Dget_space(d);
  std::vector<double> v(H5Sget_simple_extent_npoints(s));
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(s), H5Dclose(d), H5Fclose(f);
  return v;
}

bool has_dataset(const std::string& file, const std::string& name) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const bool ok = f >= 0 && H5Lexists(f, "fields", H5P_DEFAULT) > 0 && H5Lexists(f, name.c_str(), H5P_DEFAULT) > 0;
  if (f >= 0) H5Fclose(f);
  return ok;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int run(const std::string& args, const std::string& log) {
  return std::system((std::string(MM_BINARY) + " " + args + " > " + log + " 2>&1").c_str());
}

struct Trajectory {
  test::ScratchDir dir;
  std::string path = dir.file("trajectory.h5");
  std::vector<Snapshot> frames;
  Trajectory() {
    Snapshot a = test::random_packing(200, 0.6, 31);
    Snapshot b = a;
    b.step = 100, b.time = 0.5;
    for (auto& f : b.contacts->force) f *= 1.5;
    for (auto& v : b.particles.velocity) v *= -2.0;
    frames = {a, b};
    H5mdWriter w(path);
    for (const auto& s : frames) w.append(s);
    w.close();
  }
};

}  // namespace

TEST(CgCommand, WritesConservedTimeAveragedFieldsAndXdmf) {
  Trajectory t;
  const std::string out = t.dir.file("fields.h5"), log = t.dir.file("log.txt");
  ASSERT_EQ(run(fmt::format("cg {} --out {} --kernel lucy --width 1.0 --grid 16 --method direct", t.path, out), log), 0)
      << slurp(log);
  const std::string text = slurp(log);
  EXPECT_NE(text.find("C4* ="), std::string::npos) << text;
  EXPECT_NE(text.find("2 frame(s)"), std::string::npos) << text;

  const Vec3 l = t.frames[0].box.lengths();
  const double cell = l.prod() / (16 * 16 * 16);
  const auto rho = read_dataset(out, "/fields/density");
  ASSERT_EQ(rho.size(), 16u * 16 * 16);
  double mass = 0, integral = 0;
  for (double m : t.frames[0].particles.mass) mass += m;
  for (double r : rho) integral += r * cell;
  EXPECT_NEAR(integral, mass, 1e-10 * mass);
  // Box mean of the contact stress = the frame average of (1/V) sum f (x) l.
  const auto sc = read_dataset(out, "/fields/contact_stress");
  const Eigen::Matrix3d expected = 0.5 * (test::contact_virial(t.frames[0]) + test::contact_virial(t.frames[1]));
  for (int e = 0; e < 9; ++e) {
    double mean = 0;
    for (std::size_t n = 0; n < rho.size(); ++n) mean += sc[9 * n + e] / rho.size();
    EXPECT_NEAR(mean, expected(e / 3, e % 3), 1e-10 * expected.norm());
  }
  const auto x = read_dataset(out, "/grid/x");
  EXPECT_NEAR(x[0], t.frames[0].box.lo.x() + 0.5 * l.x() / 16, 1e-12);

  const std::string xdmf = slurp(t.dir.file("fields.xdmf"));
  EXPECT_NE(xdmf.find("3DCoRectMesh"), std::string::npos);
  const std::regex item("fields\\.h5:(/fields/[a-z_]+)");
  int items = 0;
  for (auto it = std::sregex_iterator(xdmf.begin(), xdmf.end(), item); it != std::sregex_iterator(); ++it, ++items)
    EXPECT_TRUE(has_dataset(out, (*it)[1].str())) << (*it)[1].str();
  EXPECT_EQ(items, 14);
}

// ParaView's own XDMF 3 reader opens fields.xdmf. pvpython takes 3-10 s to start, so this runs
// only with MM_TEST_PARAVIEW=1 (and ParaView installed).
TEST(CgCommand, ParaViewOpensTheXdmf) {
  if (!std::getenv("MM_TEST_PARAVIEW") || std::system("command -v pvpython > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "set MM_TEST_PARAVIEW=1 (needs pvpython)";
  Trajectory t;
  const std::string out = t.dir.file("fields.h5"), log = t.dir.file("log.txt");
  // A non-cubic grid and an origin with distinct components catch any axis-order mistake.
  ASSERT_EQ(run(fmt::format("cg {} --out {} --kernel lucy --width 1.0 --grid 16,12,10", t.path, out), log), 0)
      << slurp(log);
  const auto rho = read_dataset(out, "/fields/density");
  const auto x = read_dataset(out, "/grid/x"), y = read_dataset(out, "/grid/y"), z = read_dataset(out, "/grid/z");
  const std::string script = t.dir.file("open.py");
  std::ofstream(script) << "import sys\nfrom paraview.simple import *\n"
                           "r = Xdmf3ReaderS(FileName=[sys.argv[1]])\nr.UpdatePipeline()\n"
                           "d = servermanager.Fetch(r)\n"
                           "print('dims %d %d %d' % tuple(d.GetDimensions()))\n"
                           "print('bounds ' + ' '.join('%.6f' % b for b in d.GetBounds()))\n"
                           "p = d.FindPoint(" << fmt::format("{:.17g}, {:.17g}, {:.17g}", x[3], y[5], z[7]) << ")\n"
                           "print('rho %.12g' % d.GetPointData().GetArray('density').GetValue(p))\n"
                           "print('stress', d.GetPointData().GetArray('stress').GetNumberOfComponents())\n";
  const std::string pv_log = t.dir.file("pv.txt");
  ASSERT_EQ(std::system(("pvpython " + script + " " + t.dir.file("fields.xdmf") + " > " + pv_log + " 2>&1").c_str()), 0)
      << slurp(pv_log);
  const std::string pv = slurp(pv_log);
  EXPECT_NE(pv.find("dims 16 12 10"), std::string::npos) << pv;
  EXPECT_NE(pv.find(fmt::format("bounds {:.6f} {:.6f} {:.6f} {:.6f} {:.6f} {:.6f}", x.front(), x.back(), y.front(),
                                y.back(), z.front(), z.back())), std::string::npos) << pv;
  // The node (i, j, k) = (3, 5, 7) carries the value stored at [7][5][3].
  EXPECT_NE(pv.find(fmt::format("rho {:.12g}", rho[(7 * 12 + 5) * 16 + 3])), std::string::npos) << pv;
  EXPECT_NE(pv.find("stress 9"), std::string::npos) << pv;
}

TEST(CgCommand, FftAndDirectAgreeThroughTheProgram) {
  Trajectory t;
  const std::string a = t.dir.file("direct.h5"), b = t.dir.file("fft.h5"), log = t.dir.file("log.txt");
  ASSERT_EQ(run(fmt::format("cg {} --out {} --width 1.2 --grid 32 --frames 0 --method direct", t.path, a), log), 0) << slurp(log);
  ASSERT_EQ(run(fmt::format("cg {} --out {} --width 1.2 --grid 32 --frames 0:1 --method fft", t.path, b), log), 0) << slurp(log);
  const auto da = read_dataset(a, "/fields/density"), db = read_dataset(b, "/fields/density");
  double d = 0, n = 0;
  for (std::size_t i = 0; i < da.size(); ++i) d += (da[i] - db[i]) * (da[i] - db[i]), n += da[i] * da[i];
  EXPECT_LT(std::sqrt(d / n), 1e-2);
}

TEST(CgCommand, ProfileCsvAndGlobal) {
  Trajectory t;
  const std::string csv = t.dir.file("profile.csv"), log = t.dir.file("log.txt");
  ASSERT_EQ(run(fmt::format("cg {} --out {} --profile z --grid 8,8,20 --cutoff 2.5 --kernel lucy", t.path, csv), log), 0)
      << slurp(log);
  std::ifstream in(csv);
  std::string line;
  int rows = 0;
  std::getline(in, line);  // comment
  std::getline(in, line);
  EXPECT_EQ(line.substr(0, 10), "z,density,");
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 20);
  ASSERT_EQ(run(fmt::format("cg {} --global --rattlers iterative", t.path), log), 0) << slurp(log);
  EXPECT_NE(slurp(log).find("pressure P ="), std::string::npos);
}

TEST(CgCommand, BadInputGivesClearErrors) {
  Trajectory t;
  const std::string log = t.dir.file("log.txt");
  EXPECT_NE(run(fmt::format("cg {} --out {} --grid 0,4", t.path, t.dir.file("x.h5")), log), 0);
  EXPECT_NE(slurp(log).find("--grid `0,4`"), std::string::npos) << slurp(log);
  EXPECT_NE(run(fmt::format("cg {} --out {} --frames 5:9", t.path, t.dir.file("x.h5")), log), 0);
  EXPECT_NE(slurp(log).find("selects none"), std::string::npos) << slurp(log);
  std::ofstream(t.dir.file("junk.h5")) << "not hdf5";
  EXPECT_NE(run(fmt::format("cg {} --out {}", t.dir.file("junk.h5"), t.dir.file("x.h5")), log), 0);
  EXPECT_NE(slurp(log).find("junk.h5"), std::string::npos) << slurp(log);
  EXPECT_NE(run(fmt::format("cg {} --out {} --width 100", t.path, t.dir.file("x.h5")), log), 0);
  EXPECT_NE(slurp(log).find("exceeds the box length"), std::string::npos) << slurp(log);
}

TEST(CgCommand, MercuryDpmRunThroughTheDumpReaders) {
  // A real MercuryDPM run (its .data + .fstat, shared peers): the program reads it through the
  // dump readers, and the grid's box mean of the contact stress equals the dumps helper's
  // independent box_average (1/V) sum f (x) l of the same frame.
  const std::string data = std::string(MM_SHARED_DIR) + "/peers/mercurydpm/smoke.data";
  if (!std::filesystem::exists(data)) GTEST_SKIP() << data << " not found";
  test::ScratchDir dir;
  const std::string out = dir.file("fields.h5"), log = dir.file("log.txt");
  ASSERT_EQ(run(fmt::format("cg {} --out {} --frames 2 --grid 12 --kernel lucy --width 1.0 --method direct", data, out), log), 0)
      << slurp(log);
  const std::vector<Snapshot> frames = io::read_trajectory(data, {});
  ASSERT_GE(frames.size(), 3u);
  const BoxAverage expected = box_average(frames[2]);
  const auto sc = read_dataset(out, "/fields/contact_stress");
  const std::size_t nodes = sc.size() / 9;
  for (int e = 0; e < 9; ++e) {
    double mean = 0;
    for (std::size_t n = 0; n < nodes; ++n) mean += sc[9 * n + e] / nodes;
    EXPECT_NEAR(mean, expected.contact_stress(e / 3, e % 3), 1e-9 * expected.contact_stress.norm()) << e;
  }
  EXPECT_NE(slurp(log).find(fmt::format("volume fraction nu = {:.9f}", expected.volume_fraction)), std::string::npos)
      << slurp(log);
}
