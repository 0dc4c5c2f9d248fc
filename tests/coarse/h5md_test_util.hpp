#pragma once
// Shared by the tests/coarse/test_h5md_*.cpp files: synthetic snapshots with awkward doubles and a
// scratch directory that cleans itself.

#include "coarse/snapshot.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <unistd.h>
#include "../common/temp_path.hpp"

namespace mm::coarse::test {

class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string name = std::string("mm_h5md_") + (info ? info->name() : "x") + "_" +
                             std::to_string(::getpid());
    dir_ = mm::test::temp_path(name);
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

 private:
  std::filesystem::path dir_;
};

// Doubles that a lossy path (text, float, rounding) would change: random mantissas, tiny, huge,
// negative zero, a subnormal.
inline double awkward(std::mt19937_64& rng) {
  static const double special[] = {0.1, -0.0, 1e-300, 4.9e-324, 1.7976931348623157e308, -2.5e-17};
  const auto r = rng();
  if (r % 16 == 0) return special[(r >> 8) % 6];
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  return u(rng);
}
inline Vec3 awkward3(std::mt19937_64& rng) {
  const double x = awkward(rng), y = awkward(rng), z = awkward(rng);
  return Vec3(x, y, z);
}

inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), 8 * a.size()) == 0);
}
inline bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), sizeof(Vec3) * a.size()) == 0);
}

struct ContactColumns {
  bool normal = false, tangential = false, branch = false, point = false, overlap = false,
       delta_max = false;
  static ContactColumns all() { return {true, true, true, true, true, true}; }
};

// n particles with ids 100, 103, 106, ... (not 0..n-1, to catch index/id confusion).
inline Snapshot make_snapshot(std::size_t n, std::int64_t step, std::mt19937_64& rng,
                              std::size_t n_contacts = 0, ContactColumns cols = {},
                              bool with_contacts = false) {
  Snapshot s;
  s.step = step;
  s.time = 1e-4 * double(step) + 1e-19;
  s.box.lo = Vec3(-1.5, 0.0, 0.25);
  s.box.hi = Vec3(2.5, 3.0, 1.25 + double(step % 7));
  s.box.periodic = {true, false, true};
  s.box.xy = step % 2 ? 0.125 : 0.0;
  auto& p = s.particles;
  for (std::size_t i = 0; i < n; ++i) {
    p.id.push_back(100 + 3 * std::int64_t(i));
    p.position.push_back(awkward3(rng));
    p.velocity.push_back(awkward3(rng));
    p.angular_velocity.push_back(awkward3(rng));
    p.radius.push_back(0.5 + 1e-3 * double(i % 13) + 1e-17);
    p.mass.push_back(2.0 + 1e-2 * double(i % 5));
    p.type.push_back(int(i % 3));
  }
  if (with_contacts || n_contacts > 0) {
    Contacts c;
    for (std::size_t k = 0; k < n_contacts; ++k) {
      c.id_i.push_back(p.id[k % n]);
      c.id_j.push_back(p.id[(k * 7 + 1) % n]);
      c.force.push_back(awkward3(rng));
      if (cols.normal) c.force_normal.push_back(awkward3(rng));
      if (cols.tangential) c.force_tangential.push_back(awkward3(rng));
      if (cols.branch) c.branch.push_back(awkward3(rng));
      if (cols.point) c.contact_point.push_back(awkward3(rng));
      if (cols.overlap) c.overlap.push_back(awkward(rng));
      if (cols.delta_max) c.delta_max.push_back(awkward(rng));
    }
    s.contacts = std::move(c);
  }
  return s;
}

}  // namespace mm::coarse::test
