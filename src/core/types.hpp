#pragma once
// Basic linear-algebra types shared by every part of tangle.
#include <Eigen/Core>
#include <Eigen/Geometry>

/// On a hot kernel: inline every call inside it (GCC, Clang), so that the small fixed-size
/// vectors and structs its helpers return by value stay in registers.
#if defined(__GNUC__)
#define TANGLE_FLATTEN __attribute__((flatten))
#else
#define TANGLE_FLATTEN
#endif

namespace tangle {
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

/// Skew matrix [a]x with [a]x b = a x b.
inline Mat3 skew(const Vec3& a) {
  Mat3 m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
}
}  // namespace tangle
