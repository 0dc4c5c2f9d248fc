#pragma once
// The engine's small vector: three plain doubles. Eigen's fixed-size Vector3d vectorises as a
// packet of two plus one scalar and spends its time in shuffles; in the force loop this struct
// stays in registers (callgrind: 15 % fewer instructions per contact, docs/performance.md).
#include <cmath>

namespace mm::sim {

struct Vec3 {
  double v[3] = {0.0, 0.0, 0.0};

  constexpr Vec3() = default;
  constexpr Vec3(double x, double y, double z) : v{x, y, z} {}
  static constexpr Vec3 Zero() { return {}; }

  constexpr double x() const { return v[0]; }
  constexpr double y() const { return v[1]; }
  constexpr double z() const { return v[2]; }
  constexpr double operator[](int i) const { return v[i]; }

  constexpr double dot(const Vec3& o) const { return v[0] * o.v[0] + v[1] * o.v[1] + v[2] * o.v[2]; }
  constexpr double squaredNorm() const { return dot(*this); }
  double norm() const { return std::sqrt(squaredNorm()); }
  constexpr Vec3 cross(const Vec3& o) const {
    return {v[1] * o.v[2] - v[2] * o.v[1], v[2] * o.v[0] - v[0] * o.v[2], v[0] * o.v[1] - v[1] * o.v[0]};
  }

  constexpr Vec3& operator+=(const Vec3& o) { v[0] += o.v[0]; v[1] += o.v[1]; v[2] += o.v[2]; return *this; }
  constexpr Vec3& operator-=(const Vec3& o) { v[0] -= o.v[0]; v[1] -= o.v[1]; v[2] -= o.v[2]; return *this; }
  constexpr Vec3& operator*=(double s) { v[0] *= s; v[1] *= s; v[2] *= s; return *this; }
};

constexpr Vec3 operator+(Vec3 a, const Vec3& b) { return a += b; }
constexpr Vec3 operator-(Vec3 a, const Vec3& b) { return a -= b; }
constexpr Vec3 operator-(const Vec3& a) { return {-a.v[0], -a.v[1], -a.v[2]}; }
constexpr Vec3 operator*(Vec3 a, double s) { return a *= s; }
constexpr Vec3 operator*(double s, Vec3 a) { return a *= s; }
constexpr Vec3 operator/(const Vec3& a, double s) { return {a.v[0] / s, a.v[1] / s, a.v[2] / s}; }

}  // namespace mm::sim
