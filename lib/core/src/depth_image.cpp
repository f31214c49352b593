#include "fruitmesh/core/depth_image.hpp"

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/core/png.hpp"
#include "parse_util.hpp"

namespace fruitmesh {
namespace {

double require_number(const nlohmann::json& json, const char* key, const std::string& name) {
  const auto it = json.find(key);
  if (it == json.end()) throw Error(name + ": intrinsics lack '" + key + "'");
  if (!it->is_number() || !std::isfinite(it->get<double>())) {
    throw Error(name + ": intrinsics '" + key + "' is not a finite number");
  }
  return it->get<double>();
}

int optional_size(const nlohmann::json& json, const char* key, const std::string& name) {
  const auto it = json.find(key);
  if (it == json.end()) return 0;
  if (!it->is_number_integer() || it->get<long long>() <= 0 || it->get<long long>() > 1 << 16) {
    throw Error(name + ": intrinsics '" + key + "' is not a positive image size");
  }
  return it->get<int>();
}

constexpr std::uint32_t kMaxSide = 16384;  ///< no depth camera comes near this many pixels a side

/// zlib's fastest level, rows Sub-filtered, run-length strategy: OpenCV's default, with which
/// depth images were written before (the same bytes). On rendered 640x480 views it takes about
/// 1 ms a view, where libpng's defaults take 4 at level 1 (files a quarter larger) or 6.5 at
/// level 6 (1 % smaller).
constexpr PngEncodeParams kDepthPngEncoding{.compression_level = 1, .sub_filter_rle = true};

std::uint32_t read_be32(std::string_view bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(bytes[at + k]);
  return v;
}

/// CRC-32 as PNG defines it (ISO 3309, reflected polynomial 0xEDB88320).
std::uint32_t png_crc(std::string_view bytes) {
  std::uint32_t crc = 0xffffffffu;
  for (unsigned char byte : bytes) {
    crc ^= byte;
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return crc ^ 0xffffffffu;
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

Intrinsics parse_intrinsics(std::string_view json_text, const std::string& name) {
  const nlohmann::json json = nlohmann::json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (json.is_discarded()) throw Error(name + ": not valid JSON");
  if (!json.is_object()) throw Error(name + ": intrinsics must be a JSON object");
  Intrinsics in;
  in.fx = require_number(json, "fx", name);
  in.fy = require_number(json, "fy", name);
  in.cx = require_number(json, "cx", name);
  in.cy = require_number(json, "cy", name);
  const double depth_scale = require_number(json, "depth_scale", name);
  in.width = optional_size(json, "width", name);
  in.height = optional_size(json, "height", name);
  if (!(in.fx > 0) || !(in.fy > 0)) throw Error(name + ": intrinsics fx and fy must be positive");
  if (!(depth_scale > 0)) throw Error(name + ": intrinsics depth_scale must be positive");
  // Open3D states units per metre (1000), RealSense metres per unit (0.001): see the header.
  in.metres_per_unit = depth_scale >= 1 ? 1.0 / depth_scale : depth_scale;
  return in;
}

Intrinsics read_intrinsics(const std::filesystem::path& path) {
  const MappedFile file(path);
  if (file.bytes().empty()) throw_file_error(path, "empty file");
  return parse_intrinsics(file.bytes(), path.string());
}

std::string format_intrinsics(const Intrinsics& in) {
  nlohmann::ordered_json json;
  json["width"] = in.width;
  json["height"] = in.height;
  json["fx"] = in.fx;
  json["fy"] = in.fy;
  json["cx"] = in.cx;
  json["cy"] = in.cy;
  json["depth_scale"] = 1.0 / in.metres_per_unit;
  return json.dump(2) + "\n";
}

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
  depth.pixels.resize(static_cast<std::size_t>(image.width) * image.height);
  for (std::size_t i = 0; i < depth.pixels.size(); ++i) {  // PNG samples are big-endian
    depth.pixels[i] = static_cast<std::uint16_t>(image.bytes[2 * i] << 8 | image.bytes[2 * i + 1]);
  }
  return depth;
}

DepthImage read_depth_image(const std::filesystem::path& png, const std::filesystem::path& json) {
  const Intrinsics intrinsics = read_intrinsics(json);
  const MappedFile file(png);
  return decode_depth_png(file.bytes(), intrinsics, png.string());
}

PointCloud depth_to_cloud(const DepthImage& depth) {
  const Intrinsics& in = depth.intrinsics;
  PointCloud cloud;
  for (int v = 0; v < in.height; ++v) {
    for (int u = 0; u < in.width; ++u) {
      const std::uint16_t value = depth.pixels[static_cast<std::size_t>(v) * in.width + u];
      if (value == 0) continue;
      const double z = value * in.metres_per_unit;
      cloud.points.emplace_back((u - in.cx) * z / in.fx, (v - in.cy) * z / in.fy, z);
    }
  }
  return cloud;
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
