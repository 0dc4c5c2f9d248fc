#pragma once
// Helpers of the checkpoint tests: scene files, every dataset of an HDF5 file as raw bytes, the
// whole content of a file, and running the real `micromacro` program as a child process.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <fcntl.h>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace mm::sim::test {

// A small cohesive, plastic scene (friction optional): compress, relax, decompress.
inline std::string scene_text(double mu, int count, double compress_duration, int checkpoint_every,
                              std::uint64_t seed = 7) {
  return fmt::format(R"([particles]
count = {}
radius_min = 0.5
radius_max = 1.0
density = 2000
seed = {}
initial_volume_fraction = 0.3

[contact]
k = 1.5e5
k1_over_k = 0.6
kc_over_k = 1.0
phi_f = 0.05
gamma_n = 500
kt_over_k = 0.28
mu_s = {}
mu_d = {}
gammat_over_gamma = 0.2
gammab_over_gamma = 0.1
gammabr_over_gamma = 0.02

[integration]
dt = 0.0037

[[protocol]]
kind = "compress"
to = 0.62
duration = {}

[[protocol]]
kind = "relax"
duration = 5.0

[[protocol]]
kind = "decompress"
to = 0.59
duration = 8.0

[output]
observables_every = 50
snapshots_every = 1000
checkpoint_every = {}
)",
                     count, seed, mu, mu, compress_duration, checkpoint_every);
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

inline std::string file_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Every dataset of an HDF5 file: path -> its values as bytes of the file's own type.
inline std::map<std::string, std::string> h5_datasets(const std::filesystem::path& file) {
  std::map<std::string, std::string> out;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) {
    ADD_FAILURE() << file << ": cannot open";
    return out;
  }
  auto visit = [](hid_t g, const char* name, const H5L_info_t*, void* data) -> herr_t {
    auto& map = *static_cast<std::map<std::string, std::string>*>(data);
    const hid_t obj = H5Oopen(g, name, H5P_DEFAULT);
    if (obj < 0) return -1;
    if (H5Iget_type(obj) == H5I_DATASET) {
      const hid_t type = H5Dget_type(obj), space = H5Dget_space(obj);
      const hssize_t points = H5Sget_simple_extent_npoints(space);
      if (H5Tis_variable_str(type) > 0) {
        map[name] = "variable-length strings are not compared";
      } else {
        std::string bytes(static_cast<std::size_t>(points) * H5Tget_size(type), '\0');
        if (points > 0 && H5Dread(obj, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) < 0)
          bytes = "unreadable";
        map[name] = std::move(bytes);
      }
      H5Sclose(space);
      H5Tclose(type);
    }
    H5Oclose(obj);
    return 0;
  };
  if (H5Lvisit(f, H5_INDEX_NAME, H5_ITER_INC, visit, &out) < 0) ADD_FAILURE() << file << ": cannot visit";
  H5Fclose(f);
  return out;
}

// Compares two runs' folders: observables.csv byte for byte, every trajectory dataset value bit
// for bit, and the final checkpoint (the whole state) byte for byte.
inline void expect_same_run(const std::filesystem::path& a, const std::filesystem::path& b) {
  const std::string csv_a = file_text(a / "observables.csv"), csv_b = file_text(b / "observables.csv");
  EXPECT_GT(csv_a.size(), 1000u);
  EXPECT_TRUE(csv_a == csv_b) << "observables.csv differs: " << a << " vs " << b;
  const auto h5_a = h5_datasets(a / "trajectory.h5"), h5_b = h5_datasets(b / "trajectory.h5");
  EXPECT_GT(h5_a.size(), 20u);
  EXPECT_EQ(h5_a.size(), h5_b.size());
  for (const auto& [name, bytes] : h5_a) {
    const auto it = h5_b.find(name);
    if (it == h5_b.end()) {
      ADD_FAILURE() << name << " missing in " << b;
      continue;
    }
    EXPECT_TRUE(bytes == it->second) << "dataset " << name << " differs (" << bytes.size() << " vs "
                                     << it->second.size() << " bytes)";
  }
  EXPECT_TRUE(file_text(a / "checkpoint.mmck") == file_text(b / "checkpoint.mmck"))
      << "final checkpoints differ";
}

// Starts `micromacro run SCENE --out DIR --quiet [extra]`, output to DIR.log (appended).
inline pid_t start_run(const std::filesystem::path& scene, const std::filesystem::path& dir,
                       const char* extra) {
  const std::string log = dir.string() + ".log";
  const pid_t child = fork();
  if (child == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    if (extra)
      execl(MM_BINARY, MM_BINARY, "run", scene.c_str(), "--out", dir.c_str(), "--quiet", extra, nullptr);
    else
      execl(MM_BINARY, MM_BINARY, "run", scene.c_str(), "--out", dir.c_str(), "--quiet", nullptr);
    _exit(127);
  }
  return child;
}

// Runs the program to its end; returns the exit code (-1 if it did not exit normally).
inline int run_program(const std::filesystem::path& scene, const std::filesystem::path& dir,
                       const char* extra = nullptr) {
  const pid_t child = start_run(scene, dir, extra);
  int status = 0;
  waitpid(child, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace mm::sim::test
