#pragma once
/// \file
/// Camera intrinsics as the camera SDKs write them, and the lens distortion they carry.
///
/// One reader takes every format a user is likely to hold, told apart by its keys
/// (docs/formats.md, "Intrinsics"):
/// - fruitmesh's own JSON: `fx, fy, cx, cy, depth_scale`, optional `width, height`;
/// - Open3D's PinholeCameraIntrinsic JSON: `width, height, intrinsic_matrix` (9 numbers,
///   column-major);
/// - the RealSense SDK's `rs2_intrinsics` as JSON: `width, height, fx, fy, ppx, ppy, model,
///   coeffs` (five numbers), with `depth_scale` in metres per unit;
/// - ROS `sensor_msgs/CameraInfo` as JSON or YAML (`rostopic echo`, `ros2 topic echo`):
///   `width, height, K` or `k` (9 numbers, row-major), `D` or `d`, `distortion_model`; and the
///   camera_calibration YAML (`image_width, camera_matrix.data, distortion_coefficients.data`).
///
/// `depth_scale`, wherever it is given, is read as Open3D states it (units per metre, 1000 for
/// millimetre depth) when it is 1 or more and as RealSense does (metres per unit, 0.001) when
/// below 1: no depth camera has a unit of a metre or more, so the two never clash. Where a
/// format has none, its SDK's convention stands: millimetres for Open3D (its default
/// depth_scale of 1000), RealSense (the D400's 0.001 m) and ROS (REP 118's 16-bit millimetres).

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <string_view>

namespace fruitmesh {

/// Lens distortion models. In every one the coefficients are OpenCV's, in its order:
/// k1, k2, p1, p2, k3 (and k4, k5, k6 for the rational model); r^2 = x^2 + y^2 of normalised
/// image coordinates (x, y) = ((u - cx) / fx, (v - cy) / fy).
enum class Distortion {
  kNone,
  /// Brown-Conrady as OpenCV and ROS's plumb_bob apply it: an ideal point (x, y) is seen at
  /// x' = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2), and y' alike with
  /// p1 and p2 exchanged. Undistorting a pixel inverts this, by Newton's method.
  kBrownConrady,
  /// RealSense's "Modified Brown-Conrady": the tangential terms act on the radially distorted
  /// point instead of the ideal one. Inverted by Newton's method too.
  kModifiedBrownConrady,
  /// RealSense's "Inverse Brown-Conrady": the same polynomial maps a pixel's distorted
  /// coordinates to the ideal ones, so undistortion is one evaluation and distortion is the
  /// inversion.
  kInverseBrownConrady,
  /// ROS's rational_polynomial (OpenCV with 8 coefficients): the radial factor is
  /// (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6).
  kRationalPolynomial,
};

/// "none", "brown_conrady", "modified_brown_conrady", "inverse_brown_conrady",
/// "rational_polynomial".
const char* distortion_name(Distortion model);

/// Pinhole intrinsics of a depth (or colour) image, with its lens distortion.
struct Intrinsics {
  int width = 0;                   ///< pixels; 0 = not stated
  int height = 0;                  ///< pixels; 0 = not stated
  double fx = 0, fy = 0;           ///< focal lengths, pixels
  double cx = 0, cy = 0;           ///< principal point, pixels
  double metres_per_unit = 0.001;  ///< depth value 1 is this many metres
  Distortion distortion = Distortion::kNone;
  std::array<double, 8> coeffs{};  ///< k1, k2, p1, p2, k3, k4, k5, k6 (unused ones 0)
  /// Which format the file was in: "fruitmesh", "open3d", "realsense", "ros" (CameraInfo) or
  /// "ros-calibration" (camera_calibration YAML). Empty for intrinsics made in code.
  std::string format;

  /// True when the distortion model is not kNone and some coefficient is non-zero.
  bool distorted() const;
};

/// The ideal (undistorted) normalised coordinates of a pixel's distorted normalised
/// coordinates `seen`. Exact for kNone and kInverseBrownConrady; for the others Newton's
/// method, to 1e-14 in the normalised plane (about 1e-11 pixels) or where no further
/// step shrinks the residual.
Eigen::Vector2d undistort_normalized(const Intrinsics& intrinsics, const Eigen::Vector2d& seen);

/// Where the lens puts the ideal normalised point `ideal`: the inverse of
/// undistort_normalized (exact for the forward models, Newton's method for the inverse one).
Eigen::Vector2d distort_normalized(const Intrinsics& intrinsics, const Eigen::Vector2d& ideal);

/// Parses intrinsics text in any of the formats above: JSON when it starts with '{' or `name`
/// ends in ".json", YAML otherwise; `name` is used in error messages. Throws Error (one line) for
/// text that is neither, a format it cannot tell, a missing or non-finite number, a non-positive
/// focal length or depth scale, a skewed camera matrix, or a distortion model it does not know
/// (fisheye and Kannala-Brandt among them).
Intrinsics parse_intrinsics(std::string_view text, const std::string& name);
Intrinsics read_intrinsics(const std::filesystem::path& path);

/// fruitmesh's own intrinsics JSON (fx, fy, cx, cy, width, height, depth_scale in units per
/// metre; with `distortion` and `coeffs` when distorted).
std::string format_intrinsics(const Intrinsics& intrinsics);

}  // namespace fruitmesh
