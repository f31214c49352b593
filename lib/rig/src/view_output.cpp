#include "fruitmesh/rig/view_output.hpp"

#include <cmath>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/png.hpp"

namespace fruitmesh::rig {
namespace {

/// zlib level 3: within a few per cent of the smallest file at a fraction of level 9's time.
constexpr int kPngCompression = 3;

void check_sizes(const RenderedView& view, std::size_t depth, std::size_t mask) {
  const std::size_t pixels = static_cast<std::size_t>(view.width()) * view.height();
  if (view.depth_m.size() != pixels || depth != pixels || mask != pixels) {
    throw Error("rig: view, depth and mask sizes disagree");
  }
}

/// An 8-bit image of the view's size, all zero.
PngImage blank_image(const RenderedView& view, int channels) {
  PngImage image;
  image.width = view.width();
  image.height = view.height();
  image.channels = channels;
  image.bytes.assign(static_cast<std::size_t>(view.width()) * view.height() * channels, 0);
  return image;
}

}  // namespace

std::vector<std::uint8_t> crop_mask(const RenderedView& view, const CropDisc& disc) {
  std::vector<std::uint8_t> mask(view.depth_m.size(), 0);
  const double r2 = disc.radius_m * disc.radius_m;
  for (int v = 0; v < view.height(); ++v) {
    for (int u = 0; u < view.width(); ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * view.width() + u;
      if (view.depth_m[i] == 0.0) continue;
      const Vec3 p =
          transform_point(view.camera.T_world_camera, view.back_project(u, v, view.depth_m[i]));
      const double dx = p.x() - disc.x_m, dy = p.y() - disc.y_m;
      mask[i] = dx * dx + dy * dy <= r2 ? 1 : 0;
    }
  }
  return mask;
}

PointCloud view_cloud(const RenderedView& view, const std::vector<double>& depth_m,
                      const std::vector<std::uint8_t>& mask) {
  check_sizes(view, depth_m.size(), mask.size());
  PointCloud cloud;
  for (int v = 0; v < view.height(); ++v) {
    for (int u = 0; u < view.width(); ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * view.width() + u;
      if (mask[i] == 0 || depth_m[i] == 0.0) continue;
      cloud.points.push_back(view.back_project(u, v, depth_m[i]));
      cloud.colors.push_back(view.rgb[i]);
    }
  }
  return cloud;
}

DepthImage view_depth_image(const RenderedView& view, const std::vector<double>& depth_m,
                            const std::vector<std::uint8_t>& mask) {
  check_sizes(view, depth_m.size(), mask.size());
  DepthImage image;
  image.intrinsics = view.camera.intrinsics;
  image.pixels.assign(depth_m.size(), 0);
  for (std::size_t i = 0; i < depth_m.size(); ++i) {
    if (mask[i] == 0 || depth_m[i] == 0.0) continue;
    const double units = std::round(depth_m[i] / image.intrinsics.metres_per_unit);
    if (!(units >= 1.0 && units <= 65535.0)) {
      throw Error("rig: depth " + std::to_string(depth_m[i]) +
                  " m does not fit a 16-bit depth image at this depth unit");
    }
    image.pixels[i] = static_cast<std::uint16_t>(units);
  }
  return image;
}

std::string encode_rgb_png(const RenderedView& view) {
  PngImage image = blank_image(view, 3);
  if (3 * view.rgb.size() != image.bytes.size()) {
    throw Error("rig: view and colour image sizes disagree");
  }
  for (std::size_t i = 0; i < view.rgb.size(); ++i) {
    image.bytes[3 * i] = view.rgb[i].r;
    image.bytes[3 * i + 1] = view.rgb[i].g;
    image.bytes[3 * i + 2] = view.rgb[i].b;
  }
  return encode_png(image, {.compression_level = kPngCompression});
}

std::string encode_label_png(const RenderedView& view, const std::vector<std::uint8_t>& mask) {
  check_sizes(view, mask.size(), mask.size());
  PngImage image = blank_image(view, 1);
  for (std::size_t i = 0; i < mask.size(); ++i) {
    const std::int32_t label = view.label[i];
    if (mask[i] == 0 || label == kLabelNothing) continue;
    if (label > 253) throw Error("rig: label images hold at most 253 objects");
    image.bytes[i] = static_cast<std::uint8_t>(label + 1);
  }
  return encode_png(image, {.compression_level = kPngCompression});
}

}  // namespace fruitmesh::rig
