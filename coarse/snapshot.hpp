#pragma once
// The trajectory model every part of micromacro agrees on: one snapshot of a particle system and,
// when the source has them, its contacts. Readers of every format (our H5MD, LAMMPS, LIGGGHTS,
// MercuryDPM) fill it; the coarse-graining and analysis read it; the engine writes it.
//
// Conventions (docs/formats.md):
//  - contact force f is the force ON particle id_i BY particle id_j;
//  - branch vector l = x_i - x_j, minimum image: repulsion gives f . l > 0;
//  - stress is compressive-positive: sigma_c = (1/V) sum_c f (x) l.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace mm::coarse {

using Vec3 = Eigen::Vector3d;

struct Box {
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Zero();
  std::array<bool, 3> periodic{true, true, true};
  // LAMMPS triclinic tilt factors; all zero for an orthogonal box.
  double xy = 0.0, xz = 0.0, yz = 0.0;

  Vec3 lengths() const { return hi - lo; }
  double volume() const { const Vec3 l = lengths(); return l.x() * l.y() * l.z(); }
  bool triclinic() const { return xy != 0.0 || xz != 0.0 || yz != 0.0; }
  // Orthogonal boxes only: the periodic image of d closest to zero along periodic axes.
  Vec3 minimum_image(Vec3 d) const {
    const Vec3 l = lengths();
    for (int a = 0; a < 3; ++a)
      if (periodic[a] && l[a] > 0.0) d[a] -= l[a] * std::nearbyint(d[a] / l[a]);
    return d;
  }
};

struct Particles {
  std::vector<std::int64_t> id;
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;          // empty when the source has none
  std::vector<Vec3> angular_velocity;  // empty when the source has none
  std::vector<double> radius;
  std::vector<double> mass;
  std::vector<int> type;               // empty when the source has none

  std::size_t size() const { return position.size(); }
  bool has_velocity() const { return !velocity.empty(); }
  bool has_angular_velocity() const { return !angular_velocity.empty(); }
};

// One entry per contact (pair listed once). Optional columns are empty when unknown.
struct Contacts {
  std::vector<std::int64_t> id_i, id_j;  // particle ids
  std::vector<Vec3> force;               // total force on i by j
  std::vector<Vec3> force_normal;        // its normal part (optional)
  std::vector<Vec3> force_tangential;    // its tangential part (optional)
  std::vector<Vec3> branch;              // x_i - x_j, minimum image (optional: derive from positions)
  std::vector<Vec3> contact_point;       // (optional)
  std::vector<double> overlap;           // (optional)
  std::vector<double> delta_max;         // hysteresis history (optional, our engine)

  std::size_t size() const { return id_i.size(); }
};

struct Snapshot {
  std::int64_t step = 0;
  double time = 0.0;
  Box box;
  Particles particles;
  std::optional<Contacts> contacts;
  std::string source;  // file (and frame) it came from, for messages
};

}  // namespace mm::coarse
