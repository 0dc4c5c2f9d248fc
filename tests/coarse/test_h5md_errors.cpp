// Misuse of the writer and bad files given to the reader: clear errors naming the file, no crash,
// no allocation sized by a hostile header.
#include "coarse/io/h5md_reader.hpp"
#include "coarse/io/h5md_writer.hpp"
#include "h5md_test_util.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <fstream>
#include <iterator>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace mm::coarse {
namespace {

// The message of the runtime_error thrown by f ("" when nothing is thrown).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

std::string write_valid(const test::ScratchDir& dir, const std::string& name, int frames = 3) {
  const std::string file = dir.file(name);
  std::mt19937_64 rng(11);
  H5mdWriter w(file);
  for (int f = 0; f < frames; ++f) w.append(test::make_snapshot(30, f, rng, 20, test::ContactColumns::all()));
  w.append_observables(0, 0.0, {{"e", 1.0}});
  return file;
}

// A bare HDF5 file built with the C API, for layouts our writer would never produce.
struct RawFile {
  hid_t f;
  explicit RawFile(const std::string& path)
      : f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT)) {}
  ~RawFile() { H5Fclose(f); }
  void group(const char* name) { H5Gclose(H5Gcreate2(f, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)); }
};

TEST(H5mdWriterErrors, RefusesToOverwriteUnlessAsked) {
  test::ScratchDir dir;
  const std::string file = write_valid(dir, "keep.h5");
  const std::string msg = error_of([&] { H5mdWriter w(file); });
  EXPECT_TRUE(contains(msg, file)) << msg;
  EXPECT_TRUE(contains(msg, "overwrite")) << msg;
  EXPECT_EQ(H5mdReader(file).frame_count(), 3u);  // untouched

  H5mdWriterOptions opt;
  opt.overwrite = true;
  {
    std::mt19937_64 rng(1);
    H5mdWriter w(file, opt);
    w.append(test::make_snapshot(5, 0, rng));
  }
  EXPECT_EQ(H5mdReader(file).frame_count(), 1u);
}

TEST(H5mdWriterErrors, RefusesParticleSetChanges) {
  test::ScratchDir dir;
  const std::string file = dir.file("count.h5");
  std::mt19937_64 rng(12);
  H5mdWriter w(file);
  w.append(test::make_snapshot(10, 0, rng));
  std::string msg = error_of([&] { w.append(test::make_snapshot(11, 1, rng)); });
  EXPECT_TRUE(contains(msg, file) && contains(msg, "particle count changed from 10 to 11")) << msg;

  Snapshot other_ids = test::make_snapshot(10, 2, rng);
  other_ids.particles.id[3] = 7;
  msg = error_of([&] { w.append(other_ids); });
  EXPECT_TRUE(contains(msg, "ids")) << msg;

  Snapshot bigger = test::make_snapshot(10, 3, rng);
  bigger.particles.radius[0] *= 2;
  EXPECT_TRUE(contains(error_of([&] { w.append(bigger); }), "radius changed"));

  Snapshot twins = test::make_snapshot(10, 4, rng);
  twins.particles.id[1] = twins.particles.id[0];
  H5mdWriter fresh(dir.file("twins.h5"));
  EXPECT_TRUE(contains(error_of([&] { fresh.append(twins); }), "not unique"));

  Snapshot retyped = test::make_snapshot(10, 4, rng);
  retyped.particles.type[2] = 7;
  EXPECT_TRUE(contains(error_of([&] { w.append(retyped); }), "type changed"));

  Snapshot bad = test::make_snapshot(10, 4, rng);
  bad.particles.mass.pop_back();
  EXPECT_TRUE(contains(error_of([&] { w.append(bad); }), "mass has 9 entries"));

  // Refused frames leave nothing behind: the file holds the good frame only.
  w.append(test::make_snapshot(10, 5, rng));
  w.close();
  H5mdReader r(file);
  ASSERT_EQ(r.frame_count(), 2u);
  EXPECT_EQ(r.read_frame(1).step, 5);
}

TEST(H5mdWriterErrors, RefusesContactColumnChangesAndLateContacts) {
  test::ScratchDir dir;
  std::mt19937_64 rng(13);
  {
    H5mdWriter w(dir.file("cols.h5"));
    test::ContactColumns cols;
    cols.overlap = true;
    w.append(test::make_snapshot(10, 0, rng, 4, cols));
    Snapshot more = test::make_snapshot(10, 1, rng, 4, test::ContactColumns::all());
    EXPECT_TRUE(contains(error_of([&] { w.append(more); }), "cannot be added"));
    Snapshot fewer = test::make_snapshot(10, 1, rng, 4, {});
    EXPECT_TRUE(contains(error_of([&] { w.append(fewer); }), "overlap missing"));
    Snapshot ragged = test::make_snapshot(10, 1, rng, 4, cols);
    ragged.contacts->force.pop_back();
    EXPECT_TRUE(contains(error_of([&] { w.append(ragged); }), "same length"));
    Snapshot wall = test::make_snapshot(10, 1, rng, 4, cols);
    wall.contacts->id_j[2] = 0;  // not a particle id (ids are 100, 103, ...)
    EXPECT_TRUE(contains(error_of([&] { w.append(wall); }), "contact 2 joins ids"));
    Snapshot self = test::make_snapshot(10, 1, rng, 4, cols);
    self.contacts->id_j[1] = self.contacts->id_i[1];
    EXPECT_TRUE(contains(error_of([&] { w.append(self); }), "not two distinct particles"));
  }
  {
    H5mdWriter w(dir.file("late.h5"));
    w.append(test::make_snapshot(10, 0, rng));  // no contact list: contacts not recorded
    EXPECT_TRUE(contains(error_of([&] { w.append(test::make_snapshot(10, 1, rng, 3)); }),
                         "first frame had no contact list"));
  }
}

TEST(H5mdWriterErrors, RefusesObservableSetChangesAndBadNames) {
  test::ScratchDir dir;
  H5mdWriter w(dir.file("obs.h5"));
  w.append_observables(0, 0.0, {{"a", 1.0}, {"b", 2.0}});
  w.append_observables(1, 0.1, {{"b", 2.0}, {"a", 1.0}});  // order may differ
  EXPECT_TRUE(contains(error_of([&] { w.append_observables(2, 0.2, {{"a", 1.0}}); }), "{a, b}"));
  EXPECT_TRUE(contains(error_of([&] { w.append_observables(2, 0.2, {{"a", 1.0}, {"c", 1.0}}); }),
                       "differ"));
  EXPECT_TRUE(contains(error_of([&] { w.append_observables(2, 0.2, {{"a/b", 1.0}}); }), "invalid"));
  EXPECT_TRUE(contains(error_of([&] { w.append_observables(2, 0.2, {{"a", 1.0}, {"a", 1.0}}); }),
                       "twice"));
}

TEST(H5mdReaderErrors, NotHdf5NotH5mdNoPositions) {
  test::ScratchDir dir;
  const std::string text = dir.file("text.h5");
  std::ofstream(text) << "ITEM: TIMESTEP\n0\n";
  std::string msg = error_of([&] { H5mdReader r(text); });
  EXPECT_EQ(msg, text + ": not a readable HDF5 file");
  EXPECT_FALSE(is_h5md_file(text));

  EXPECT_TRUE(contains(error_of([&] { H5mdReader r(dir.file("absent.h5")); }), "no such file"));
  EXPECT_FALSE(is_h5md_file(dir.file("absent.h5")));

  const std::string plain = dir.file("plain.h5");
  { RawFile f(plain); f.group("data"); }
  msg = error_of([&] { H5mdReader r(plain); });
  EXPECT_EQ(msg, plain + ": not an H5MD file (no /h5md group)");
  EXPECT_FALSE(is_h5md_file(plain));

  const std::string empty = dir.file("empty_h5md.h5");
  { RawFile f(empty); f.group("h5md"); f.group("particles"); }
  EXPECT_TRUE(is_h5md_file(empty));
  msg = error_of([&] { H5mdReader r(empty); });
  EXPECT_EQ(msg, empty + ": missing /particles/all/position");
}

TEST(H5mdReaderErrors, TruncatedCopiesAreReportedNotCrashed) {
  test::ScratchDir dir;
  const std::string good = write_valid(dir, "good.h5");
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 10000u);
  for (std::size_t keep : {std::size_t(0), std::size_t(4), std::size_t(600), bytes.size() / 2,
                           bytes.size() - 1}) {
    const std::string cut = dir.file("cut.h5");
    std::ofstream(cut, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(keep));
    const std::string msg = error_of([&] {
      H5mdReader r(cut);
      for (std::size_t f = 0; f < r.frame_count(); ++f) r.read_frame(f);
    });
    EXPECT_TRUE(contains(msg, cut + ": not a readable HDF5 file")) << keep << ": " << msg;
    EXPECT_FALSE(is_h5md_file(cut)) << keep;
  }
}

TEST(H5mdReaderErrors, CorruptContactOffsetsAreCaughtBeforeAllocating) {
  test::ScratchDir dir;
  const std::string file = write_valid(dir, "corrupt.h5");
  auto poke = [&](const char* dataset, std::int64_t frame, std::int64_t value) {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t ds = H5Dopen2(f, dataset, H5P_DEFAULT);
    const hid_t fs = H5Dget_space(ds);
    const hsize_t start = hsize_t(frame), one = 1;
    H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, nullptr, &one, nullptr);
    const hid_t ms = H5Screate_simple(1, &one, nullptr);
    H5Dwrite(ds, H5T_NATIVE_INT64, ms, fs, H5P_DEFAULT, &value);
    H5Sclose(ms);
    H5Sclose(fs);
    H5Dclose(ds);
    H5Fclose(f);
  };
  poke("/contacts/all/count", 1, std::int64_t(1) << 40);  // 10^12 contacts
  std::string msg = error_of([&] { H5mdReader(file).read_frame(1); });
  EXPECT_TRUE(contains(msg, file) && contains(msg, "corrupt contacts")) << msg;
  EXPECT_NO_THROW(H5mdReader(file).read_frame(0));

  poke("/contacts/all/count", 1, 20);
  poke("/contacts/all/offset", 1, -5);
  msg = error_of([&] { H5mdReader(file).read_frame(1); });
  EXPECT_TRUE(contains(msg, "negative")) << msg;
}

// Sets element `flat` (row-major over the whole dataset) of a dataset of a closed file.
template <class T>
void poke_element(const std::string& file, const char* dataset, hid_t type, hsize_t flat, T value) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  const hid_t ds = H5Dopen2(f, dataset, H5P_DEFAULT);
  if (ds < 0) {
    H5Fclose(f);
    throw std::logic_error(std::string("the test pokes a dataset the file does not have: ") + dataset);
  }
  const hid_t fs = H5Dget_space(ds);
  std::vector<T> all(static_cast<std::size_t>(H5Sget_simple_extent_npoints(fs)));
  H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, all.data());
  all.at(flat) = value;
  H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, all.data());
  H5Sclose(fs);
  H5Dclose(ds);
  H5Fclose(f);
}

// What the dump readers refuse, the H5MD reader refuses too, naming the file and the dataset:
// a non-positive radius or mass (curves divided by them), two particles of one id, a contact of
// a particle with itself, contacts sampled at other steps than the positions (frames were
// paired by index: the curves' row of step 1000 used the contacts of step 2000).
TEST(H5mdReaderErrors, ImpossibleParticlesAndContactsAreRefused) {
  test::ScratchDir dir;
  const auto copy = [&](const std::string& name) {
    const std::string file = write_valid(dir, name);
    EXPECT_NO_THROW(H5mdReader(file).read_frame(1));  // valid before the poke
    return file;
  };
  const auto frame_error = [](const std::string& file, std::size_t frame) {
    return error_of([&] { H5mdReader(file).read_frame(frame); });
  };
  std::string file = copy("radius.h5");
  poke_element(file, "/particles/all/radius", H5T_NATIVE_DOUBLE, 7, -0.5);  // all frames: time-independent
  std::string msg = frame_error(file, 1);
  EXPECT_TRUE(contains(msg, file) && contains(msg, "/particles/all/radius frame 1") && contains(msg, "-0.5"))
      << msg;

  file = copy("mass.h5");
  poke_element(file, "/particles/all/mass", H5T_NATIVE_DOUBLE, 4, 0.0);
  EXPECT_TRUE(contains(frame_error(file, 0), "mass")) << frame_error(file, 0);

  file = copy("ids.h5");
  poke_element<std::int64_t>(file, "/particles/all/id", H5T_NATIVE_INT64, 3, 112);  // ids are 100 + 3 k
  msg = error_of([&] { H5mdReader reader(file); });
  EXPECT_TRUE(contains(msg, file) && contains(msg, "particle id 112 appears twice")) << msg;

  file = copy("self.h5");
  std::int64_t first = 0;
  {
    const H5mdReader reader(file);
    first = reader.read_contacts(0).id_i.at(2);
  }
  poke_element<std::int64_t>(file, "/contacts/all/id_j", H5T_NATIVE_INT64, 2, first);
  msg = frame_error(file, 0);
  EXPECT_TRUE(contains(msg, "contact 2 joins particle " + std::to_string(first) + " with itself")) << msg;

  file = copy("steps.h5");
  poke_element<std::int64_t>(file, "/contacts/all/step", H5T_NATIVE_INT64, 1, 999);
  msg = error_of([&] { H5mdReader reader(file); });
  EXPECT_TRUE(contains(msg, file) && contains(msg, "/contacts/all/step of frame 1 is 999")) << msg;
}

TEST(H5mdReaderErrors, HugeDeclaredParticleCountWithoutDataIsRefused) {
  // 2^32 particles (96 GiB per frame), and 2^62 whose byte size overflows 64 bits.
  test::ScratchDir dir;
  for (int log2n : {32, 62}) {
    const std::string file = dir.file("huge.h5");
    {
      RawFile f(file);
      f.group("h5md");
      f.group("particles");
      f.group("particles/all");
      f.group("particles/all/position");
      const hsize_t dims[3] = {1, hsize_t(1) << log2n, 3}, chunk[3] = {1, 1024, 3};
      const hid_t space = H5Screate_simple(3, dims, nullptr);
      const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
      H5Pset_chunk(dcpl, 3, chunk);
      const hid_t ds = H5Dcreate2(f.f, "particles/all/position/value", H5T_IEEE_F64LE, space,
                                  H5P_DEFAULT, dcpl, H5P_DEFAULT);
      ASSERT_GE(ds, 0) << log2n;
      H5Dclose(ds);
      H5Pclose(dcpl);
      H5Sclose(space);
    }
    const std::string msg = error_of([&] { H5mdReader r(file); });
    EXPECT_TRUE(contains(msg, file) && contains(msg, "corrupt file")) << msg;
  }
}

TEST(H5mdReaderErrors, BitFlipsInMetadataGiveErrorsNotCrashes) {
  // The writer aligns every object to 4 KiB, so a small file keeps its metadata at the start of
  // its 4 KiB pages: flip bits there and read everything in a forked child, which must either
  // succeed or throw std::runtime_error (exit 0 or 7).
#if defined(__SANITIZE_ADDRESS__)
  // Under AddressSanitizer, libhdf5 1.10.8 itself is caught reading out of bounds while decoding
  // some corrupted object headers (H5Aexists -> H5O__msg_iterate_real): an HDF5 bug, not ours.
  GTEST_SKIP() << "libhdf5 reads out of bounds on some corrupted headers (seen under ASan)";
#endif
  test::ScratchDir dir;
  const std::string good = dir.file("good.h5");
  {
    std::mt19937_64 rng(31);
    H5mdWriter w(good);
    for (int f = 0; f < 2; ++f) w.append(test::make_snapshot(3, f, rng, 2, test::ContactColumns::all()));
    w.append_observables(0, 0.0, {{"e", 1.0}});
  }
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::mt19937_64 rng(32);
  int errors = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::string b = bytes;
    for (int k = 0; k < 8; ++k) {
      const std::size_t at = (rng() % ((b.size() + 4095) / 4096)) * 4096 + rng() % 512;
      if (at < b.size()) b[at] ^= char(1 << (rng() % 8));
    }
    const std::string bad = dir.file("flipped.h5");
    std::ofstream(bad, std::ios::binary | std::ios::trunc).write(b.data(), std::streamsize(b.size()));
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::alarm(20);
      try {
        H5mdReader r(bad);
        for (std::size_t f = 0; f < r.frame_count(); ++f) r.read_frame(f);
        for (const auto& name : r.observable_names()) r.read_observable(name);
        ::_exit(0);
      } catch (const std::runtime_error&) {
        ::_exit(7);
      } catch (...) {
        ::_exit(2);
      }
    }
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << "trial " << trial << ": reader killed by signal "
                                   << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    ASSERT_TRUE(WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 7)
        << "trial " << trial << ": exit " << WEXITSTATUS(status) << " (2: not a runtime_error)";
    errors += WEXITSTATUS(status) == 7;
  }
  EXPECT_GT(errors, 10);  // the flips did reach the metadata
}

}  // namespace
}  // namespace mm::coarse
