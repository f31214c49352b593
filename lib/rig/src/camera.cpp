#include "fruitmesh/rig/camera.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh::rig {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

}  // namespace

Intrinsics intrinsics_from_fov(int width, int height, double horizontal_fov_deg,
                               double vertical_fov_deg, double metres_per_unit) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
    throw Error("camera: image size " + std::to_string(width) + "x" + std::to_string(height) +
                " is not between 1 and 16384 pixels a side");
  }
  for (const double fov : {horizontal_fov_deg, vertical_fov_deg}) {
    if (!(fov > 0.0 && fov < 180.0)) {
      throw Error("camera: field of view " + std::to_string(fov) + " deg is not in (0, 180)");
    }
  }
  if (!(metres_per_unit > 0.0 && std::isfinite(metres_per_unit))) {
    throw Error("camera: depth unit must be a positive number of metres");
  }
  Intrinsics in;
  in.width = width;
  in.height = height;
  in.fx = width / (2.0 * std::tan(0.5 * horizontal_fov_deg * kDegToRad));
  in.fy = height / (2.0 * std::tan(0.5 * vertical_fov_deg * kDegToRad));
  in.cx = 0.5 * (width - 1);
  in.cy = 0.5 * (height - 1);
  in.metres_per_unit = metres_per_unit;
  return in;
}

Intrinsics sr300_depth_intrinsics() {
  // 640 x 480 pixels over 68 x 54 degrees, depth in units of 1/8 mm: camera.hpp gives the
  // sources.
  return intrinsics_from_fov(640, 480, 68.0, 54.0, 0.000125);
}

Mat4 top_down_camera_pose(const Vec3& target_world, double height_m, double roll_deg) {
  if (!(height_m > 0.0 && std::isfinite(height_m))) {
    throw Error("camera: height above the table must be a positive number of metres");
  }
  if (!std::isfinite(roll_deg) || !target_world.allFinite()) {
    throw Error("camera: pose values must be finite");
  }
  // Columns are the camera axes in world coordinates: x = +x, y = -y, z = -z at roll 0.
  Mat3 R_world_camera0;
  R_world_camera0 << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const Mat3 roll = Eigen::AngleAxisd(roll_deg * kDegToRad, Vec3::UnitZ()).toRotationMatrix();
  Mat4 T = Mat4::Identity();
  T.topLeftCorner<3, 3>() = R_world_camera0 * roll;
  T.topRightCorner<3, 1>() = Vec3(target_world.x(), target_world.y(), height_m);
  return T;
}

Mat4 tilted_camera_pose(const Vec3& target_world, double distance_m, double roll_deg,
                        double tilt_deg, double azimuth_deg) {
  if (!std::isfinite(tilt_deg) || !std::isfinite(azimuth_deg) || std::abs(tilt_deg) >= 90.0) {
    throw Error("camera: tilt must be a finite angle below 90 degrees, azimuth finite");
  }
  const Mat4 top = top_down_camera_pose(target_world, distance_m, roll_deg);
  // Turn the top-down camera about the horizontal axis through the target that lies at
  // azimuth + 90 degrees: the optical axis keeps passing through the target.
  const double a = (azimuth_deg + 90.0) * kDegToRad;
  const Mat3 turn = Eigen::AngleAxisd(tilt_deg * kDegToRad, Vec3(std::cos(a), std::sin(a), 0.0))
                        .toRotationMatrix();
  Mat4 T = Mat4::Identity();
  T.topLeftCorner<3, 3>() = turn * top.topLeftCorner<3, 3>();
  T.topRightCorner<3, 1>() = target_world + turn * Vec3(0.0, 0.0, distance_m);
  return T;
}

}  // namespace fruitmesh::rig
