#pragma once
/// \file
/// Depth images: a 16-bit PNG plus intrinsics (fruitmesh/core/intrinsics.hpp: fruitmesh's,
/// Open3D's, RealSense's and ROS's files), and the images that come aligned with one: colour
/// and instance labels. A zero pixel means "no depth" and gives no point.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "fruitmesh/core/intrinsics.hpp"
#include "fruitmesh/core/point_cloud.hpp"

namespace fruitmesh {

/// A 16-bit depth image, row-major, with its intrinsics.
struct DepthImage {
  Intrinsics intrinsics;
  std::vector<std::uint16_t> pixels;  ///< width * height values, 0 = no depth
};

/// Decodes a 16-bit single-channel PNG held in memory; throws Error for anything else.
DepthImage decode_depth_png(std::string_view png_bytes, const Intrinsics& intrinsics,
                            const std::string& name);
DepthImage read_depth_image(const std::filesystem::path& png, const std::filesystem::path& json);

/// The rays of an image's pixels as normalised coordinates (x/z, y/z), the pixel centre at
/// integer coordinates as OpenCV and RealSense do, undistorted where the lens is
/// (undistort_normalized): one back-projection for every caller.
class PixelRays {
 public:
  explicit PixelRays(const Intrinsics& intrinsics);
  bool distorted() const { return distorted_; }
  /// The ideal pinhole's x/z of each column and y/z of each row (the lens aside).
  const std::vector<double>& x_over_z() const { return x_; }
  const std::vector<double>& y_over_z() const { return y_; }
  /// The ray of pixel (u, v), undistorted.
  Eigen::Vector2d ray(int u, int v) const {
    return distorted_ ? undistort_normalized(intrinsics_, {x_[u], y_[v]})
                      : Eigen::Vector2d(x_[u], y_[v]);
  }
  /// The point on `ray` at depth z.
  static Vec3 at_depth(const Eigen::Vector2d& ray, double z) {
    return {ray.x() * z, ray.y() * z, z};
  }

 private:
  Intrinsics intrinsics_;
  bool distorted_;
  std::vector<double> x_, y_;
};

/// A depth image's points with the pixel each came from.
struct DepthCloud {
  PointCloud cloud;                   ///< camera frame (x right, y down, z forward), metres
  std::vector<std::uint32_t> pixels;  ///< per point, its pixel v * width + u
};

/// Back-projects every non-zero pixel to a point in the camera frame, the pixel centre at
/// integer coordinates as OpenCV and RealSense do; a distorted lens's pixels are undistorted
/// first (undistort_normalized). Points are in pixel order.
DepthCloud depth_to_cloud_with_pixels(const DepthImage& depth);
PointCloud depth_to_cloud(const DepthImage& depth);

/// An 8-bit RGB image aligned with a depth image (the same pixel grid), row-major.
struct ColorImage {
  int width = 0, height = 0;
  std::vector<Rgb8> pixels;
};
/// Decodes a PNG of any colour type as RGB (png.hpp's kRgb8), at most `max_side` pixels a
/// side; Error for anything else.
ColorImage decode_color_png(std::string_view png_bytes, const std::string& name, int max_side);
/// The same from a file, at most 16384 pixels a side.
ColorImage read_color_image(const std::filesystem::path& png);

/// Gives every point of `depth_cloud` the colour of its pixel. Error naming `name` when the
/// image is not of the depth image's size.
void attach_colors(DepthCloud& depth_cloud, const ColorImage& color, int width, int height,
                   const std::string& name);

/// An instance label image: 8- or 16-bit grey, 0 for background, each object its own value.
struct LabelImage {
  int width = 0, height = 0;
  std::vector<std::uint16_t> labels;
};
/// Decodes an 8- or 16-bit grey PNG as labels, at most `max_side` pixels a side; Error naming
/// `name` for anything else.
LabelImage decode_label_png(std::string_view png_bytes, const std::string& name, int max_side);
/// The same from a file, at most 16384 pixels a side.
LabelImage read_label_image(const std::filesystem::path& png);

/// Writes the PNG and its intrinsics JSON, both atomically.
void write_depth_image(const std::filesystem::path& png, const std::filesystem::path& json,
                       const DepthImage& depth);

}  // namespace fruitmesh
