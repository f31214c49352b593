#pragma once
/// \file
/// Geometry value types shared by every module: points are Eigen 3-vectors in metres.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace fruitmesh {

using Vec3 = Eigen::Vector3d;  ///< a point or direction, metres
using Mat3 = Eigen::Matrix3d;  ///< a rotation or covariance
using Mat4 = Eigen::Matrix4d;  ///< a rigid transform T_a_b (maps frame b to frame a)

/// Applies a rigid transform to a point: T * (p, 1).
inline Vec3 transform_point(const Mat4& T, const Vec3& p) {
  return T.topLeftCorner<3, 3>() * p + T.topRightCorner<3, 1>();
}

/// Inverse of a rigid transform (rotation and translation only): T_b_a from T_a_b.
inline Mat4 rigid_inverse(const Mat4& T_a_b) {
  Mat4 T_b_a = Mat4::Identity();
  const Mat3 R = T_a_b.topLeftCorner<3, 3>().transpose();
  T_b_a.topLeftCorner<3, 3>() = R;
  T_b_a.topRightCorner<3, 1>() = -R * T_a_b.topRightCorner<3, 1>();
  return T_b_a;
}

/// An 8-bit RGB colour.
struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8&, const Rgb8&) = default;
};

}  // namespace fruitmesh
