#include "fruitmesh/core/depth_image.hpp"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/core/png.hpp"
#include "parse_util.hpp"

namespace fruitmesh {
namespace {

/// Sample i of a 16-bit grey PNG image: PNG stores samples big-endian.
std::uint16_t sample16(const PngImage& image, std::size_t i) {
  return static_cast<std::uint16_t>(image.bytes[2 * i] << 8 | image.bytes[2 * i + 1]);
}

/// One value a pixel of a decoded image, `pixel(i)` for pixel i in row-major order.
template <typename T, typename Pixel>
std::vector<T> per_pixel(const PngImage& image, Pixel pixel) {
  std::vector<T> out(static_cast<std::size_t>(image.width) * image.height);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = pixel(i);
  return out;
}

constexpr std::uint32_t kMaxSide = 16384;  ///< no depth camera comes near this many pixels a side

/// zlib's fastest level, rows Sub-filtered, run-length strategy: OpenCV's default, with which
/// depth images were written before (the same bytes); several times faster than libpng's
/// defaults for files about as small (docs/results.md, "Measured choices in the code").
constexpr PngEncodeParams kDepthPngEncoding{.compression_level = 1, .sub_filter_rle = true};

std::uint32_t read_be32(std::string_view bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(bytes[at + k]);
  return v;
}

/// CRC-32 as PNG defines it (ISO 3309), zlib's: the same polynomial, table-driven.
std::uint32_t png_crc(std::string_view bytes) {
  return static_cast<std::uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())));
}

/// Walks the PNG's chunks before the decoder sees them: lengths within the file, every CRC
/// right, IHDR first and of a 16-bit grey image of sane size, IDAT present, IEND last. A
/// truncated, corrupt or lying file is refused here with a clear message, instead of inside
/// libpng (which prints to stderr) or after allocating what a lying header asks for.
void check_png_structure(std::string_view png, const std::string& name) {
  static constexpr unsigned char kMagic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (png.size() < 8 || std::memcmp(png.data(), kMagic, 8) != 0) {
    throw Error(name + ": not a PNG file");
  }
  std::size_t at = 8;
  bool seen_idat = false;
  for (int chunk = 0;; ++chunk) {
    if (png.size() - at < 12) throw Error(name + ": truncated PNG (no IEND chunk)");
    const std::uint32_t length = read_be32(png, at);
    if (length > png.size() - at - 12) throw Error(name + ": truncated PNG chunk");
    const std::string_view type = png.substr(at + 4, 4);
    const std::string_view data = png.substr(at + 8, length);
    if (png_crc(png.substr(at + 4, 4 + length)) != read_be32(png, at + 8 + length)) {
      throw Error(name + ": corrupt PNG (bad CRC in a " + detail::TextCursor::printable(type) +
                  " chunk)");
    }
    if (chunk == 0) {
      if (type != "IHDR" || length != 13) throw Error(name + ": PNG does not start with IHDR");
      const std::uint32_t width = read_be32(data, 0), height = read_be32(data, 4);
      if (width == 0 || height == 0 || width > kMaxSide || height > kMaxSide) {
        throw Error(name + ": PNG header claims " + std::to_string(width) + "x" +
                    std::to_string(height) + " pixels");
      }
      const int bit_depth = static_cast<unsigned char>(data[8]);
      const int colour_type = static_cast<unsigned char>(data[9]);
      if (bit_depth != 16 || colour_type != 0) {
        throw Error(name + ": depth PNG must be 16-bit single-channel (got " +
                    std::to_string(bit_depth) + "-bit colour type " + std::to_string(colour_type) +
                    ")");
      }
    }
    seen_idat = seen_idat || type == "IDAT";
    at += 12 + static_cast<std::size_t>(length);
    if (type == "IEND") break;
  }
  if (!seen_idat) throw Error(name + ": PNG has no image data");
}

}  // namespace

DepthImage decode_depth_png(std::string_view png_bytes, const Intrinsics& intrinsics,
                            const std::string& name) {
  check_png_structure(png_bytes, name);
  const PngImage image =
      decode_png(png_bytes, name, PngLayout::kGrey16Exact, static_cast<int>(kMaxSide));
  if ((intrinsics.width && intrinsics.width != image.width) ||
      (intrinsics.height && intrinsics.height != image.height)) {
    throw Error(name + ": image is " + std::to_string(image.width) + "x" +
                std::to_string(image.height) + " but the intrinsics say " +
                std::to_string(intrinsics.width) + "x" + std::to_string(intrinsics.height));
  }
  DepthImage depth;
  depth.intrinsics = intrinsics;
  depth.intrinsics.width = image.width;
  depth.intrinsics.height = image.height;
  depth.pixels = per_pixel<std::uint16_t>(image, [&](std::size_t i) { return sample16(image, i); });
  return depth;
}

DepthImage read_depth_image(const std::filesystem::path& png, const std::filesystem::path& json) {
  const Intrinsics intrinsics = read_intrinsics(json);
  const MappedFile file(png);
  return decode_depth_png(file.bytes(), intrinsics, png.string());
}

PixelRays::PixelRays(const Intrinsics& intrinsics)
    : intrinsics_(intrinsics), distorted_(intrinsics.distorted()) {
  // The pinhole rays' x/z and y/z per column and row, once: a frame has a million pixels.
  x_.resize(static_cast<std::size_t>(std::max(0, intrinsics.width)));
  y_.resize(static_cast<std::size_t>(std::max(0, intrinsics.height)));
  for (std::size_t u = 0; u < x_.size(); ++u) {
    x_[u] = (static_cast<double>(u) - intrinsics.cx) / intrinsics.fx;
  }
  for (std::size_t v = 0; v < y_.size(); ++v) {
    y_[v] = (static_cast<double>(v) - intrinsics.cy) / intrinsics.fy;
  }
}

DepthCloud depth_to_cloud_with_pixels(const DepthImage& depth) {
  const Intrinsics& in = depth.intrinsics;
  const PixelRays rays(in);
  DepthCloud out;
  const auto valid = static_cast<std::size_t>(
      depth.pixels.size() - std::count(depth.pixels.begin(), depth.pixels.end(), 0));
  out.cloud.points.reserve(valid);
  out.pixels.reserve(valid);
  for (int v = 0; v < in.height; ++v) {
    for (int u = 0; u < in.width; ++u) {
      const std::size_t pixel = static_cast<std::size_t>(v) * in.width + u;
      const std::uint16_t value = depth.pixels[pixel];
      if (value == 0) continue;
      out.cloud.points.push_back(PixelRays::at_depth(rays.ray(u, v), value * in.metres_per_unit));
      out.pixels.push_back(static_cast<std::uint32_t>(pixel));
    }
  }
  return out;
}

PointCloud depth_to_cloud(const DepthImage& depth) {
  return std::move(depth_to_cloud_with_pixels(depth).cloud);
}

ColorImage decode_color_png(std::string_view png_bytes, const std::string& name, int max_side) {
  const PngImage image = decode_png(png_bytes, name, PngLayout::kRgb8, max_side);
  return {.width = image.width,
          .height = image.height,
          .pixels = per_pixel<Rgb8>(image, [&](std::size_t i) {
            return Rgb8{image.bytes[3 * i], image.bytes[3 * i + 1], image.bytes[3 * i + 2]};
          })};
}

ColorImage read_color_image(const std::filesystem::path& png) {
  const MappedFile file(png);
  return decode_color_png(file.bytes(), png.string(), static_cast<int>(kMaxSide));
}

void attach_colors(DepthCloud& depth_cloud, const ColorImage& color, int width, int height,
                   const std::string& name) {
  if (color.width != width || color.height != height) {
    throw Error(name + ": colour image is " + std::to_string(color.width) + "x" +
                std::to_string(color.height) + " but the depth image " + std::to_string(width) +
                "x" + std::to_string(height) + " (it must be aligned to the depth)");
  }
  depth_cloud.cloud.colors.resize(depth_cloud.pixels.size());
  for (std::size_t i = 0; i < depth_cloud.pixels.size(); ++i) {
    depth_cloud.cloud.colors[i] = color.pixels[depth_cloud.pixels[i]];
  }
}

LabelImage decode_label_png(std::string_view png_bytes, const std::string& name, int max_side) {
  const PngImage image = decode_png(png_bytes, name, PngLayout::kGreyLabels, max_side);
  return {.width = image.width,
          .height = image.height,
          .labels = per_pixel<std::uint16_t>(image, [&](std::size_t i) {
            return image.bit_depth == 8 ? image.bytes[i] : sample16(image, i);
          })};
}

LabelImage read_label_image(const std::filesystem::path& png) {
  const MappedFile file(png);
  return decode_label_png(file.bytes(), png.string(), static_cast<int>(kMaxSide));
}

void write_depth_image(const std::filesystem::path& png, const std::filesystem::path& json,
                       const DepthImage& depth) {
  const Intrinsics& in = depth.intrinsics;
  if (in.width <= 0 || in.height <= 0 ||
      depth.pixels.size() != static_cast<std::size_t>(in.width) * in.height) {
    throw Error(png.string() + ": depth image size does not match its pixels");
  }
  PngImage image;
  image.width = in.width;
  image.height = in.height;
  image.bit_depth = 16;
  image.bytes.resize(2 * depth.pixels.size());
  for (std::size_t i = 0; i < depth.pixels.size(); ++i) {
    image.bytes[2 * i] = static_cast<std::uint8_t>(depth.pixels[i] >> 8);
    image.bytes[2 * i + 1] = static_cast<std::uint8_t>(depth.pixels[i] & 0xff);
  }
  write_file_atomically(png, encode_png(image, kDepthPngEncoding));
  write_file_atomically(json, format_intrinsics(in));
}

}  // namespace fruitmesh
