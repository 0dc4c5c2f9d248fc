// H5MD files of other writers: the minimal H5MD 1.1 layout (no ids, radii, box offset; a
// time-independent box; fixed-interval step/time) is read with the documented defaults.
#include "coarse/io/h5md_reader.hpp"
#include "coarse/io/h5md_writer.hpp"
#include "h5md_test_util.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>

namespace mm::coarse {
namespace {

// Minimal C-API writer for layouts our writer does not produce.
class ForeignFile {
 public:
  explicit ForeignFile(const std::string& path)
      : f_(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT)) {}
  ~ForeignFile() { H5Fclose(f_); }
  void group(const char* name) {
    H5Gclose(H5Gcreate2(f_, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  }
  void doubles(const char* name, std::vector<hsize_t> dims, const std::vector<double>& v) {
    write(name, dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data());
  }
  // A scalar dataset (H5MD fixed-interval step or time) with an optional offset attribute.
  template <class T>
  void interval(const char* name, hid_t file_type, hid_t mem_type, T increment, const T* offset) {
    const hid_t ds = write(name, {}, file_type, mem_type, &increment, false);
    if (offset) {
      const hid_t sp = H5Screate(H5S_SCALAR);
      const hid_t a = H5Acreate2(ds, "offset", file_type, sp, H5P_DEFAULT, H5P_DEFAULT);
      H5Awrite(a, mem_type, offset);
      H5Aclose(a);
      H5Sclose(sp);
    }
    H5Dclose(ds);
  }
  void boundary(const char* group, const char* const (&b)[3]) {
    const hid_t g = H5Gopen2(f_, group, H5P_DEFAULT);
    const hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, H5T_VARIABLE);  // variable-length strings, as h5py writes them
    const hsize_t three = 3;
    const hid_t sp = H5Screate_simple(1, &three, nullptr);
    const hid_t a = H5Acreate2(g, "boundary", t, sp, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, t, b);
    H5Aclose(a);
    H5Sclose(sp);
    H5Tclose(t);
    H5Gclose(g);
  }

 private:
  hid_t write(const char* name, std::vector<hsize_t> dims, hid_t ft, hid_t mt, const void* data,
              bool close = true) {
    const hid_t sp = dims.empty() ? H5Screate(H5S_SCALAR)
                                  : H5Screate_simple(int(dims.size()), dims.data(), nullptr);
    const hid_t ds = H5Dcreate2(f_, name, ft, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(ds, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    H5Sclose(sp);
    if (close) {
      H5Dclose(ds);
      return H5I_INVALID_HID;
    }
    return ds;
  }
  hid_t f_;
};

TEST(H5mdForeign, MinimalH5mdWithFixedIntervalSampling) {
  test::ScratchDir dir;
  const std::string file = dir.file("foreign.h5");
  {
    ForeignFile f(file);
    f.group("h5md");
    f.group("particles");
    f.group("particles/all");
    f.group("particles/all/box");
    const char* const b[3] = {"periodic", "none", "periodic"};
    f.boundary("particles/all/box", b);
    f.doubles("particles/all/box/edges", {3}, {4, 5, 6});  // time-independent box
    f.group("particles/all/position");
    std::vector<double> pos;
    for (int fr = 0; fr < 3; ++fr)
      for (int i = 0; i < 2; ++i) pos.insert(pos.end(), {double(fr), double(i), 0.5});
    f.doubles("particles/all/position/value", {3, 2, 3}, pos);
    const std::int64_t step_offset = 5;
    f.interval<std::int64_t>("particles/all/position/step", H5T_STD_I64LE, H5T_NATIVE_INT64, 10,
                             &step_offset);  // no time: H5MD 1.1 makes it optional
    f.group("observables");
    f.group("observables/temperature");
    f.doubles("observables/temperature/value", {4}, {1, 2, 3, 4});
    f.interval<std::int64_t>("observables/temperature/step", H5T_STD_I64LE, H5T_NATIVE_INT64, 2,
                             nullptr);
    const double t0 = 0.25;
    f.interval<double>("observables/temperature/time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 0.5, &t0);
  }
  H5mdReader r(file);
  ASSERT_EQ(r.frame_count(), 3u);
  ASSERT_EQ(r.particle_count(), 2u);
  EXPECT_FALSE(r.has_contacts());
  EXPECT_EQ(r.steps(), (std::vector<std::int64_t>{5, 15, 25}));
  const Snapshot s = r.read_frame(2);
  EXPECT_EQ(s.step, 25);
  EXPECT_TRUE(std::isnan(s.time));
  EXPECT_EQ(s.particles.id, (std::vector<std::int64_t>{0, 1}));
  EXPECT_EQ(s.particles.position[1], Vec3(2, 1, 0.5));
  EXPECT_TRUE(s.particles.radius.empty());
  EXPECT_EQ(s.box.lo, Vec3::Zero());
  EXPECT_EQ(s.box.hi, Vec3(4, 5, 6));
  EXPECT_EQ(s.box.periodic, (std::array<bool, 3>{true, false, true}));
  EXPECT_FALSE(s.box.triclinic());

  const auto t = r.read_observable("temperature");
  EXPECT_EQ(t.step, (std::vector<std::int64_t>{0, 2, 4, 6}));
  EXPECT_EQ(t.time, (std::vector<double>{0.25, 0.75, 1.25, 1.75}));
  EXPECT_EQ(t.value, (std::vector<double>{1, 2, 3, 4}));
}

TEST(H5mdForeign, StepsAndTimesOfOurFilesWithoutReadingFrames) {
  test::ScratchDir dir;
  const std::string file = dir.file("ours.h5");
  std::mt19937_64 rng(41);
  std::vector<double> times;
  {
    H5mdWriter w(file);
    for (int f = 0; f < 4; ++f) {
      const Snapshot s = test::make_snapshot(5, 7 * f, rng);
      times.push_back(s.time);
      w.append(s);
    }
  }
  H5mdReader r(file);
  EXPECT_EQ(r.steps(), (std::vector<std::int64_t>{0, 7, 14, 21}));
  EXPECT_TRUE(test::same_bits(r.times(), times));
}

}  // namespace
}  // namespace mm::coarse
