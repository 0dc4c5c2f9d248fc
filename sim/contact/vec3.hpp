#pragma once
// One small-vector type for the whole engine: Eigen's fixed-size vector inlines fully.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace mm::sim {
using Vec3 = Eigen::Vector3d;
}
