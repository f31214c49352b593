#include "fruitmesh/core/intrinsics.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "yaml_subset.hpp"

namespace fruitmesh {
namespace {

using Json = nlohmann::json;
using Vec2 = Eigen::Vector2d;

/// Every model's name, as distortion_name gives it and as the readers take it.
constexpr std::pair<Distortion, const char*> kDistortionNames[] = {
    {Distortion::kNone, "none"},
    {Distortion::kBrownConrady, "brown_conrady"},
    {Distortion::kModifiedBrownConrady, "modified_brown_conrady"},
    {Distortion::kInverseBrownConrady, "inverse_brown_conrady"},
    {Distortion::kRationalPolynomial, "rational_polynomial"},
};

// ---- distortion ----------------------------------------------------------------------------

/// The Brown-Conrady polynomial of OpenCV's order k1 k2 p1 p2 k3 (k4 k5 k6 rational), applied
/// to `p`; `modified` applies the tangential terms to the radially scaled point (RealSense).
Vec2 brown_conrady(const std::array<double, 8>& k, const Vec2& p, bool rational, bool modified) {
  const double r2 = p.squaredNorm();
  double radial = 1 + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
  if (rational) radial /= 1 + r2 * (k[5] + r2 * (k[6] + r2 * k[7]));
  const Vec2 q = modified ? Vec2(radial * p) : p;
  const double qr2 = q.squaredNorm();
  const double x = modified ? q.x() : radial * p.x();
  const double y = modified ? q.y() : radial * p.y();
  return {x + 2 * k[2] * q.x() * q.y() + k[3] * (qr2 + 2 * q.x() * q.x()),
          y + 2 * k[3] * q.x() * q.y() + k[2] * (qr2 + 2 * q.y() * q.y())};
}

/// The model's own polynomial: ideal -> seen for the forward models, seen -> ideal for
/// RealSense's inverse one.
Vec2 apply_polynomial(const Intrinsics& in, const Vec2& p) {
  switch (in.distortion) {
    case Distortion::kNone:
      return p;
    case Distortion::kBrownConrady:
    case Distortion::kInverseBrownConrady:
      return brown_conrady(in.coeffs, p, false, false);
    case Distortion::kModifiedBrownConrady:
      return brown_conrady(in.coeffs, p, false, true);
    case Distortion::kRationalPolynomial:
      return brown_conrady(in.coeffs, p, true, false);
  }
  return p;
}

/// Solves apply_polynomial(x) = target by Newton's method with a central-difference Jacobian,
/// from x = target (the polynomial is the identity plus small terms over a camera's field).
Vec2 invert_polynomial(const Intrinsics& in, const Vec2& target) {
  constexpr double kTolerance = 1e-14;  // normalised units: ~1e-11 px for a 600 px focal length
  constexpr double kStep = 1e-7;        // difference step: the cube root of double's epsilon
                                        // times the unit scale, for central differences
  constexpr int kMaxIterations = 50;
  Vec2 x = target;
  double residual_norm = std::numeric_limits<double>::infinity();
  for (int it = 0; it < kMaxIterations; ++it) {
    const Vec2 residual = apply_polynomial(in, x) - target;
    const double norm = residual.norm();
    if (norm < kTolerance || !(norm < residual_norm)) break;
    residual_norm = norm;
    Eigen::Matrix2d J;
    for (int c = 0; c < 2; ++c) {
      Vec2 h = Vec2::Zero();
      h[c] = kStep;
      J.col(c) = (apply_polynomial(in, x + h) - apply_polynomial(in, x - h)) / (2 * kStep);
    }
    x -= J.partialPivLu().solve(residual);
  }
  return x;
}

// ---- reading -------------------------------------------------------------------------------

double number_at(const Json& json, const char* key, const std::string& name) {
  const auto it = json.find(key);
  if (it == json.end()) throw Error(name + ": intrinsics lack '" + key + "'");
  if (!it->is_number() || !std::isfinite(it->get<double>())) {
    throw Error(name + ": intrinsics '" + key + "' is not a finite number");
  }
  return it->get<double>();
}

int size_at(const Json& json, const char* key, const std::string& name, bool required) {
  const auto it = json.find(key);
  if (it == json.end()) {
    if (required) throw Error(name + ": intrinsics lack '" + key + "'");
    return 0;
  }
  if (!it->is_number_integer() || it->get<long long>() <= 0 || it->get<long long>() > 1 << 16) {
    throw Error(name + ": intrinsics '" + key + "' is not a positive image size");
  }
  return it->get<int>();
}

/// A list of finite numbers at `key`, of one of the lengths allowed.
std::vector<double> numbers_at(const Json& json, const char* key, const std::string& name,
                               const std::vector<std::size_t>& lengths) {
  const auto it = json.find(key);
  if (it == json.end()) throw Error(name + ": intrinsics lack '" + key + "'");
  if (!it->is_array()) throw Error(name + ": intrinsics '" + key + "' is not a list of numbers");
  std::vector<double> out;
  for (const Json& v : *it) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      throw Error(name + ": intrinsics '" + key + "' holds something that is not a finite number");
    }
    out.push_back(v.get<double>());
  }
  if (std::find(lengths.begin(), lengths.end(), out.size()) == lengths.end()) {
    std::string expected;
    for (std::size_t n : lengths) expected += (expected.empty() ? "" : " or ") + std::to_string(n);
    throw Error(name + ": intrinsics '" + key + "' has " + std::to_string(out.size()) +
                " numbers (expected " + expected + ")");
  }
  return out;
}

/// The intrinsics of a format that must state the image size, begun: the format's name and
/// the size under `width_key` and `height_key`.
Intrinsics sized_intrinsics(const char* format, const Json& json, const char* width_key,
                            const char* height_key, const std::string& name) {
  Intrinsics in;
  in.format = format;
  in.width = size_at(json, width_key, name, true);
  in.height = size_at(json, height_key, name, true);
  return in;
}

/// `depth_scale` when given (units per metre if >= 1, metres per unit below), else `fallback`
/// metres per unit.
double metres_per_unit(const Json& json, const std::string& name, double fallback) {
  if (!json.contains("depth_scale")) return fallback;
  const double scale = number_at(json, "depth_scale", name);
  if (!(scale > 0)) throw Error(name + ": intrinsics depth_scale must be positive");
  return scale >= 1 ? 1.0 / scale : scale;
}

/// fx, fy, cx, cy from a 3x3 camera matrix, refusing skew and a last row other than 0 0 1.
void set_camera_matrix(Intrinsics& in, const std::vector<double>& m, bool column_major,
                       const std::string& name, const char* key) {
  const auto at = [&](int r, int c) { return column_major ? m[3 * c + r] : m[3 * r + c]; };
  if (at(0, 1) != 0 || at(1, 0) != 0 || at(2, 0) != 0 || at(2, 1) != 0 || at(2, 2) != 1) {
    throw Error(name + ": intrinsics '" + key +
                "' is not a pinhole camera matrix [fx 0 cx; 0 fy cy; 0 0 1] (" +
                (column_major ? "column" : "row") + "-major)");
  }
  in.fx = at(0, 0);
  in.fy = at(1, 1);
  in.cx = at(0, 2);
  in.cy = at(1, 2);
}

std::string normalized_model_name(std::string text) {
  if (text.rfind("distortion.", 0) == 0) text = text.substr(11);  // pyrealsense2's str()
  for (char& c : text) c = c == ' ' || c == '-' ? '_' : static_cast<char>(std::tolower(c));
  return text;
}

/// A model named as RealSense (string or rs2_distortion number) or ROS names it.
Distortion distortion_from(const Json& model, const std::string& name) {
  if (model.is_number_integer()) {
    // rs2_distortion's values, librealsense/include/librealsense2/h/rs_types.h.
    switch (model.get<long long>()) {
      case 0:
        return Distortion::kNone;
      case 1:
        return Distortion::kModifiedBrownConrady;
      case 2:
        return Distortion::kInverseBrownConrady;
      case 4:
        return Distortion::kBrownConrady;
      default:
        throw Error(name + ": intrinsics distortion model " + model.dump() +
                    " (rs2_distortion) is not supported: fruitmesh undistorts none, "
                    "Brown-Conrady, modified and inverse Brown-Conrady, rational_polynomial");
    }
  }
  if (!model.is_string()) throw Error(name + ": intrinsics distortion model is not a name");
  const std::string key = normalized_model_name(model.get<std::string>());
  if (key.empty()) return Distortion::kNone;
  if (key == "plumb_bob") return Distortion::kBrownConrady;  // ROS's name for it
  for (const auto& [distortion, distortion_key] : kDistortionNames) {
    if (key == distortion_key) return distortion;
  }
  throw Error(name + ": intrinsics distortion model '" + model.get<std::string>() +
              "' is not supported: fruitmesh undistorts none, Brown-Conrady (plumb_bob), "
              "modified and inverse Brown-Conrady, rational_polynomial");
}

void set_distortion(Intrinsics& in, Distortion model, const std::vector<double>& coeffs,
                    const std::string& name) {
  const std::size_t needed = model == Distortion::kRationalPolynomial ? 8 : 4;
  if (model != Distortion::kNone && !coeffs.empty() && coeffs.size() < needed) {
    throw Error(name + ": intrinsics model " + distortion_name(model) + " needs " +
                std::to_string(needed) + " coefficients, the file gives " +
                std::to_string(coeffs.size()));
  }
  in.distortion = model;
  for (std::size_t i = 0; i < std::min(coeffs.size(), in.coeffs.size()); ++i) {
    in.coeffs[i] = coeffs[i];
  }
  if (model == Distortion::kNone &&
      std::any_of(coeffs.begin(), coeffs.end(), [](double c) { return c != 0; })) {
    throw Error(name + ": intrinsics give distortion coefficients but no distortion model");
  }
}

Intrinsics from_fruitmesh(const Json& json, const std::string& name) {
  Intrinsics in;
  in.format = "fruitmesh";
  in.fx = number_at(json, "fx", name);
  in.fy = number_at(json, "fy", name);
  in.cx = number_at(json, "cx", name);
  in.cy = number_at(json, "cy", name);
  if (!json.contains("depth_scale")) throw Error(name + ": intrinsics lack 'depth_scale'");
  in.metres_per_unit = metres_per_unit(json, name, 0);
  in.width = size_at(json, "width", name, false);
  in.height = size_at(json, "height", name, false);
  if (json.contains("distortion")) {
    set_distortion(in, distortion_from(json["distortion"], name),
                   numbers_at(json, "coeffs", name, {5, 8}), name);
  }
  return in;
}

Intrinsics from_open3d(const Json& json, const std::string& name) {
  Intrinsics in = sized_intrinsics("open3d", json, "width", "height", name);
  set_camera_matrix(in, numbers_at(json, "intrinsic_matrix", name, {9}), true, name,
                    "intrinsic_matrix");
  in.metres_per_unit = metres_per_unit(json, name, 0.001);
  return in;
}

Intrinsics from_realsense(const Json& json, const std::string& name) {
  Intrinsics in = sized_intrinsics("realsense", json, "width", "height", name);
  in.fx = number_at(json, "fx", name);
  in.fy = number_at(json, "fy", name);
  in.cx = number_at(json, "ppx", name);
  in.cy = number_at(json, "ppy", name);
  in.metres_per_unit = metres_per_unit(json, name, 0.001);
  const Json model = json.contains("model") ? json["model"] : Json("none");
  const std::vector<double> coeffs =
      json.contains("coeffs") ? numbers_at(json, "coeffs", name, {5}) : std::vector<double>{};
  set_distortion(in, distortion_from(model, name), coeffs, name);
  return in;
}

/// ROS's distortion: `distortion_model` names the model of `coeffs`; none without them.
void set_ros_distortion(Intrinsics& in, const Json& json, const std::vector<double>& coeffs,
                        const std::string& name) {
  const Json model = json.contains("distortion_model") ? json["distortion_model"] : Json("");
  set_distortion(in, coeffs.empty() ? Distortion::kNone : distortion_from(model, name), coeffs,
                 name);
}

/// ROS CameraInfo: `K`/`D` (ROS 1) or `k`/`d` (ROS 2).
Intrinsics from_ros(const Json& json, const std::string& name) {
  Intrinsics in = sized_intrinsics("ros", json, "width", "height", name);
  const char* K = json.contains("K") ? "K" : "k";
  const char* D = json.contains("D") ? "D" : "d";
  set_camera_matrix(in, numbers_at(json, K, name, {9}), false, name, K);
  in.metres_per_unit = metres_per_unit(json, name, 0.001);
  const std::vector<double> coeffs =
      json.contains(D) ? numbers_at(json, D, name, {0, 4, 5, 8}) : std::vector<double>{};
  set_ros_distortion(in, json, coeffs, name);
  return in;
}

/// camera_calibration's YAML (camera_info_manager): matrices as {rows, cols, data}.
Intrinsics from_ros_calibration(const Json& json, const std::string& name) {
  const auto data = [&](const char* key) {
    if (!json[key].is_object() || !json[key].contains("data")) {
      throw Error(name + ": intrinsics '" + key + "' has no 'data' list");
    }
    return json[key];
  };
  Intrinsics in = sized_intrinsics("ros-calibration", json, "image_width", "image_height", name);
  set_camera_matrix(in, numbers_at(data("camera_matrix"), "data", name, {9}), false, name,
                    "camera_matrix");
  in.metres_per_unit = metres_per_unit(json, name, 0.001);
  std::vector<double> coeffs;
  if (json.contains("distortion_coefficients")) {
    coeffs = numbers_at(data("distortion_coefficients"), "data", name, {0, 4, 5, 8});
  }
  set_ros_distortion(in, json, coeffs, name);
  return in;
}

}  // namespace

const char* distortion_name(Distortion model) {
  for (const auto& [distortion, name] : kDistortionNames) {
    if (distortion == model) return name;
  }
  return "none";
}

bool Intrinsics::distorted() const {
  return distortion != Distortion::kNone &&
         std::any_of(coeffs.begin(), coeffs.end(), [](double c) { return c != 0; });
}

Eigen::Vector2d undistort_normalized(const Intrinsics& in, const Eigen::Vector2d& seen) {
  if (!in.distorted()) return seen;
  if (in.distortion == Distortion::kInverseBrownConrady) return apply_polynomial(in, seen);
  return invert_polynomial(in, seen);
}

Eigen::Vector2d distort_normalized(const Intrinsics& in, const Eigen::Vector2d& ideal) {
  if (!in.distorted()) return ideal;
  if (in.distortion == Distortion::kInverseBrownConrady) return invert_polynomial(in, ideal);
  return apply_polynomial(in, ideal);
}

Intrinsics parse_intrinsics(std::string_view text, const std::string& name) {
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) throw Error(name + ": empty intrinsics file");
  Json json;
  const bool json_name = name.size() >= 5 && name.compare(name.size() - 5, 5, ".json") == 0;
  if (text[first] == '{' || json_name) {
    json = Json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (json.is_discarded()) throw Error(name + ": not valid JSON");
  } else {
    json = detail::parse_yaml_subset(text, name);
  }
  if (!json.is_object()) throw Error(name + ": intrinsics must be a JSON or YAML mapping");
  Intrinsics in;
  if (json.contains("intrinsic_matrix")) {
    in = from_open3d(json, name);
  } else if (json.contains("ppx")) {
    in = from_realsense(json, name);
  } else if (json.contains("K") || json.contains("k")) {
    in = from_ros(json, name);
  } else if (json.contains("camera_matrix")) {
    in = from_ros_calibration(json, name);
  } else if (json.contains("fx") || json.contains("cx") || json.contains("depth_scale")) {
    in = from_fruitmesh(json, name);
  } else {
    throw Error(name +
                ": intrinsics in no known format (expected fruitmesh's fx/fy/cx/cy/depth_scale, "
                "Open3D's intrinsic_matrix, RealSense's ppx/ppy or ROS CameraInfo's K)");
  }
  if (!(in.fx > 0) || !(in.fy > 0)) throw Error(name + ": intrinsics fx and fy must be positive");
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
  if (in.distorted()) {
    json["distortion"] = distortion_name(in.distortion);
    const std::size_t n = in.distortion == Distortion::kRationalPolynomial ? 8 : 5;
    json["coeffs"] = std::vector<double>(in.coeffs.begin(), in.coeffs.begin() + n);
  }
  return json.dump(2) + "\n";
}

}  // namespace fruitmesh
