#include "fruitmesh/rig/noise.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "fruitmesh/core/distance_transform.hpp"
#include "fruitmesh/core/error.hpp"
#include "random.hpp"

namespace fruitmesh::rig {

namespace {

/// An occluder must stand this far in front of the line of sight to the second imager or the
/// emitter: more than the depth a steep but visible surface changes across the half pixel
/// that rounding the line's projection costs, far less than the centimetres a fruit stands
/// above the table it hides.
constexpr double kOcclusionToleranceM = 0.002;

/// Multipath biases below this are not counted (NoiseResult::multipath): a tenth of a
/// millimetre, below every model's quantisation step.
constexpr double kMultipathCountM = 1e-4;

/// Every model's name, in the order of NoiseModel.
constexpr std::pair<NoiseModel, const char*> kNoiseModelNames[] = {
    {NoiseModel::kNone, "none"}, {NoiseModel::kSr300, "sr300"}, {NoiseModel::kD435, "d435"},
    {NoiseModel::kTof, "tof"},   {NoiseModel::kGauss, "gauss"},
};

bool is_kept(const std::vector<std::uint8_t>* mask, std::size_t i) {
  return mask == nullptr || (*mask)[i] != 0;
}

/// Whether the camera-frame surface point of pixel (u, v) at clean depth z is seen from the
/// point (offset_m, 0, 0): the segment between them, projected into this camera's image, must
/// pass in front of every surface the camera sees along it. Past the nearest depth of the view
/// nothing can stand in the way; past the image's border nothing is known, so it counts as seen.
bool seen_from(const RenderedView& view, int u, int v, double z, double offset_m,
               double nearest_depth_m) {
  const Intrinsics& k = view.camera.intrinsics;
  const Vec3 p = view.back_project(u, v, z);
  const Vec3 d = Vec3(offset_m, 0.0, 0.0) - p;
  const double t_end = 1.0 - nearest_depth_m / p.z();
  if (!(t_end > 0.0)) return true;
  const Vec3 end = p + t_end * d;
  const double du = k.fx * end.x() / end.z() + k.cx - u;
  const double dv = k.fy * end.y() / end.z() + k.cy - v;
  // Half-pixel steps along the projected segment.
  const int steps = std::max(1, static_cast<int>(std::ceil(2.0 * std::hypot(du, dv))));
  for (int s = 1; s <= steps; ++s) {
    const Vec3 q = p + (t_end * s / steps) * d;
    const long uq = std::lround(k.fx * q.x() / q.z() + k.cx);
    const long vq = std::lround(k.fy * q.y() / q.z() + k.cy);
    if (uq < 0 || vq < 0 || uq >= view.width() || vq >= view.height()) return true;
    const double seen = view.depth_m[static_cast<std::size_t>(vq) * view.width() + uq];
    if (seen > 0.0 && seen < q.z() - kOcclusionToleranceM) return false;
  }
  return true;
}

/// Stereo holes: pixels whose surface point the second imager or the emitter cannot see.
void drop_occluded(const RenderedView& view, const NoiseParams& p,
                   const std::vector<std::uint8_t>* mask, NoiseResult& result) {
  double nearest = std::numeric_limits<double>::infinity();
  for (const double z : view.depth_m) {
    if (z > 0.0) nearest = std::min(nearest, z);
  }
  const int w = view.width(), h = view.height();
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      const double z = view.depth_m[i];
      if (z == 0.0 || !is_kept(mask, i)) continue;
      const bool seen =
          seen_from(view, u, v, z, p.stereo_baseline_m, nearest) &&
          (p.emitter_offset_m == 0.0 || seen_from(view, u, v, z, p.emitter_offset_m, nearest));
      if (!seen) {
        result.depth_m[i] = 0.0;
        ++result.dropped_occluded;
      }
    }
  }
}

/// Foreground fattening: a pixel with a nearer surface within fatten_px pixels, across a depth
/// edge, takes the nearest depth of its window.
void fatten_edges(const RenderedView& view, const NoiseParams& p,
                  const std::vector<std::uint8_t>* mask, NoiseResult& result) {
  const int w = view.width(), h = view.height(), r = p.fatten_px;
  const std::vector<double>& clean = view.depth_m;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      if (result.depth_m[i] == 0.0 || !is_kept(mask, i)) continue;
      double nearest = clean[i];
      for (int dv = std::max(-r, -v); dv <= std::min(r, h - 1 - v); ++dv) {
        for (int du = std::max(-r, -u); du <= std::min(r, w - 1 - u); ++du) {
          const double z = clean[static_cast<std::size_t>(v + dv) * w + (u + du)];
          if (z > 0.0) nearest = std::min(nearest, z);
        }
      }
      if (clean[i] - nearest > p.edge_jump_m) {
        result.depth_m[i] = nearest;
        ++result.fattened;
      }
    }
  }
}

/// Flying pixels: an edge pixel moves a uniform fraction of the way to the neighbour whose
/// depth differs most, judged on the noise-free depth so that noise does not create edges.
void add_flying_pixels(const RenderedView& view, const NoiseParams& p,
                       const std::vector<std::uint8_t>* mask, detail::Random& rng,
                       NoiseResult& result) {
  const int w = view.width(), h = view.height();
  const std::vector<double>& clean = view.depth_m;
  std::vector<double>& depth = result.depth_m;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      // Holes stay holes, and a fattened pixel already holds its neighbour's depth.
      if (clean[i] == 0.0 || depth[i] != clean[i] || !is_kept(mask, i)) continue;
      double target = clean[i];
      const auto consider = [&](std::size_t j) {
        if (clean[j] != 0.0 && std::abs(clean[j] - clean[i]) > std::abs(target - clean[i])) {
          target = clean[j];
        }
      };
      if (u > 0) consider(i - 1);
      if (u + 1 < w) consider(i + 1);
      if (v > 0) consider(i - static_cast<std::size_t>(w));
      if (v + 1 < h) consider(i + static_cast<std::size_t>(w));
      if (std::abs(target - clean[i]) <= p.edge_jump_m) continue;
      if (rng.uniform() >= p.flying_probability) continue;
      depth[i] = clean[i] + rng.uniform() * (target - clean[i]);
      ++result.flying;
    }
  }
}

/// Image distance, in pixels, from every pixel to the nearest object pixel (label > table).
std::vector<double> pixels_to_nearest_object(const RenderedView& view) {
  std::vector<std::uint8_t> object(view.label.size());
  for (std::size_t i = 0; i < object.size(); ++i) object[i] = view.label[i] > kLabelTable;
  return chamfer_distance(object, view.width(), view.height());
}

/// Multipath: object points read deeper by bias * exp(-height / decay), table points by
/// bias * exp(-distance / decay), the distance to the nearest object taken in the image and
/// turned into metres at the point's depth. The table is the world plane z = 0.
void add_multipath(const RenderedView& view, const NoiseParams& p,
                   const std::vector<std::uint8_t>* mask, NoiseResult& result) {
  const std::vector<double> to_object = pixels_to_nearest_object(view);
  const Intrinsics& k = view.camera.intrinsics;
  const int w = view.width(), h = view.height();
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      if (result.depth_m[i] == 0.0 || !is_kept(mask, i)) continue;
      const double z = view.depth_m[i];
      double distance_m = 0.0;
      if (view.label[i] > kLabelTable) {
        const Vec3 world = transform_point(view.camera.T_world_camera, view.back_project(u, v, z));
        distance_m = std::max(0.0, world.z());
      } else {
        distance_m = to_object[i] * z / k.fx;
      }
      const double bias = p.multipath_bias_m * std::exp(-distance_m / p.multipath_decay_m);
      result.depth_m[i] += bias;
      if (bias > kMultipathCountM) ++result.multipath;
    }
  }
}

}  // namespace

void check_noise_params(const NoiseParams& p) {
  const auto probability = [](double x) { return x >= 0.0 && x <= 1.0; };
  const auto non_negative = [](double x) { return x >= 0.0 && std::isfinite(x); };
  if (!non_negative(p.scale)) throw Error("noise: scale must be a non-negative number");
  if (!non_negative(p.axial_sigma_ref_m) || !(p.axial_ref_depth_m > 0.0) ||
      !non_negative(p.axial_exponent)) {
    throw Error("noise: axial sigma and exponent must be non-negative, reference depth positive");
  }
  if (!non_negative(p.stereo_baseline_m) || !non_negative(p.stereo_subpixel_px) ||
      !non_negative(p.emitter_offset_m) || p.fatten_px < 0 || p.fatten_px > 16) {
    throw Error(
        "noise: stereo baseline, subpixel error and emitter offset must be non-negative, "
        "fattening 0-16 pixels");
  }
  if (!non_negative(p.quantisation_m)) {
    throw Error("noise: quantisation step must be a non-negative number of metres");
  }
  if (!probability(p.dropout_probability) || !probability(p.flying_probability)) {
    throw Error("noise: dropout and flying-pixel probabilities must be in [0, 1]");
  }
  const bool grazing_off = p.grazing_start_deg == 90.0 && p.grazing_end_deg == 90.0;
  if (!grazing_off && !(p.grazing_start_deg >= 0.0 && p.grazing_start_deg < p.grazing_end_deg &&
                        p.grazing_end_deg <= 90.0)) {
    throw Error("noise: grazing angles must satisfy 0 <= start < end <= 90 degrees");
  }
  if (!(p.edge_jump_m > 0.0)) throw Error("noise: edge jump must be positive");
  if (!non_negative(p.multipath_bias_m) || !(p.multipath_decay_m > 0.0)) {
    throw Error("noise: multipath bias must be non-negative and its decay length positive");
  }
  if (!(p.min_range_m >= 0.0 && p.min_range_m < p.max_range_m)) {
    throw Error("noise: working range must satisfy 0 <= min < max");
  }
}

NoiseModel parse_noise_model(std::string_view name) {
  for (const auto& [model, model_name] : kNoiseModelNames) {
    if (name == model_name) return model;
  }
  throw Error("unknown noise model '" + std::string(name) +
              "' (expected none, sr300, d435, tof or gauss)");
}

std::string noise_model_name(NoiseModel model) {
  for (const auto& [named, name] : kNoiseModelNames) {
    if (named == model) return name;
  }
  return "none";
}

std::vector<NoiseModel> sensor_noise_models() {
  std::vector<NoiseModel> models;
  for (const auto& entry : kNoiseModelNames) {
    if (entry.first != NoiseModel::kNone) models.push_back(entry.first);
  }
  return models;
}

NoiseParams noise_preset(NoiseModel model) {
  NoiseParams p;  // sr300
  p.model = model;
  switch (model) {
    case NoiseModel::kNone:
    case NoiseModel::kSr300:
      break;
    case NoiseModel::kD435:
      // Active stereo: RealSense D435 baseline 50 mm; subpixel accuracy 0.08 px (Intel,
      // "Tuning depth cameras for best performance", 2019: 0.05-0.1 px). Emitter assumed
      // midway between the imagers. Depth unit 1 mm (the D400 series' default). The
      // datasheet's minimum depth is 0.28 m at 1280x720 and falls with resolution; 0.1 m
      // keeps the rig's 0.25 m views.
      p.stereo_baseline_m = 0.05;
      p.stereo_subpixel_px = 0.08;
      p.emitter_offset_m = 0.025;
      p.fatten_px = 1;
      p.quantisation_m = 0.001;
      p.dropout_probability = 0.005;
      p.grazing_start_deg = 75.0;
      p.grazing_end_deg = 88.0;
      p.flying_probability = 0.05;
      p.min_range_m = 0.1;
      p.max_range_m = 10.0;
      break;
    case NoiseModel::kTof:
      // Kinect v2-like continuous-wave time of flight: axial noise of a millimetre or so that
      // grows slowly with range (Fankhauser et al., "Kinect v2 for mobile robot navigation",
      // ICAR 2015); every pixel straddling a depth edge mixes both returns; multipath makes
      // concave corners read millimetres deep (Fuchs, "Multipath interference compensation in
      // time-of-flight camera images", ICPR 2010). Depth in millimetres. The Kinect v2 starts
      // at 0.5 m; 0.2 m keeps the rig's heights.
      p.axial_sigma_ref_m = 0.001;
      p.axial_exponent = 1.0;
      p.quantisation_m = 0.001;
      p.dropout_probability = 0.01;
      p.grazing_start_deg = 75.0;
      p.grazing_end_deg = 88.0;
      p.flying_probability = 1.0;
      p.multipath_bias_m = 0.003;
      p.multipath_decay_m = 0.01;
      p.min_range_m = 0.2;
      p.max_range_m = 4.5;
      break;
    case NoiseModel::kGauss:
      // A generic sensor: Gaussian axial noise 0.5 mm at 0.3 m growing as z^2, 2% dropout,
      // flying pixels on silhouettes, no quantisation and no grazing loss.
      p.axial_sigma_ref_m = 0.0005;
      p.axial_exponent = 2.0;
      p.quantisation_m = 0.0;
      p.dropout_probability = 0.02;
      p.grazing_start_deg = 90.0;
      p.grazing_end_deg = 90.0;
      p.flying_probability = 0.3;
      p.min_range_m = 0.05;
      p.max_range_m = 10.0;
      break;
  }
  return p;
}

double axial_sigma_m(double depth_m, const NoiseParams& params, double focal_px) {
  if (params.model == NoiseModel::kNone) return 0.0;
  if (params.stereo_baseline_m > 0.0) {
    if (!(focal_px > 0.0)) throw Error("noise: the stereo law needs a positive focal length");
    return params.scale * depth_m * depth_m * params.stereo_subpixel_px /
           (focal_px * params.stereo_baseline_m);
  }
  const double ratio = depth_m / params.axial_ref_depth_m;
  const double growth =
      params.axial_exponent == 2.0 ? ratio * ratio : std::pow(ratio, params.axial_exponent);
  return params.scale * params.axial_sigma_ref_m * growth;
}

NoiseResult apply_noise(const RenderedView& view, const NoiseParams& params,
                        const std::vector<std::uint8_t>* mask) {
  check_noise_params(params);
  if (view.depth_m.size() != view.cos_incidence.size() ||
      view.depth_m.size() != view.label.size() ||
      view.depth_m.size() != static_cast<std::size_t>(view.width()) * view.height() ||
      (mask != nullptr && mask->size() != view.depth_m.size())) {
    throw Error("noise: rendered view or mask is inconsistent");
  }
  NoiseResult result;
  result.depth_m = view.depth_m;
  for (std::size_t i = 0; i < result.depth_m.size(); ++i) {
    if (!is_kept(mask, i)) result.depth_m[i] = 0.0;
  }
  if (params.model == NoiseModel::kNone) return result;
  // Geometry first (what the sensor cannot see, where matching smears an edge), then the
  // random mechanisms in one seeded stream: flying pixels, then per pixel the axial draw and
  // the grazing and random dropout draws.
  if (params.stereo_baseline_m > 0.0) drop_occluded(view, params, mask, result);
  if (params.fatten_px > 0) fatten_edges(view, params, mask, result);
  detail::Random rng(params.seed);
  add_flying_pixels(view, params, mask, rng, result);
  if (params.multipath_bias_m > 0.0) add_multipath(view, params, mask, result);
  std::vector<double>& depth = result.depth_m;
  const bool grazing = params.grazing_start_deg < 90.0;
  const double cos_start = std::cos(params.grazing_start_deg * std::numbers::pi / 180.0);
  const double ramp_deg = params.grazing_end_deg - params.grazing_start_deg;
  const double focal_px = view.camera.intrinsics.fx;
  for (std::size_t i = 0; i < depth.size(); ++i) {
    if (depth[i] == 0.0) continue;
    double z = depth[i] + axial_sigma_m(depth[i], params, focal_px) * rng.normal();
    if (params.quantisation_m > 0.0) {
      z = std::round(z / params.quantisation_m) * params.quantisation_m;
    }
    const double grazing_draw = rng.uniform();
    const double random_draw = rng.uniform();
    depth[i] = 0.0;
    if (z < params.min_range_m || z > params.max_range_m) {
      ++result.dropped_range;
      continue;
    }
    const double cos_incidence = view.cos_incidence[i];
    if (grazing && cos_incidence < cos_start) {
      const double angle_deg =
          std::acos(std::clamp(cos_incidence, 0.0, 1.0)) * 180.0 / std::numbers::pi;
      const double drop = std::clamp((angle_deg - params.grazing_start_deg) / ramp_deg, 0.0, 1.0);
      if (grazing_draw < drop) {
        ++result.dropped_grazing;
        continue;
      }
    }
    if (random_draw < params.dropout_probability) {
      ++result.dropped_random;
      continue;
    }
    depth[i] = z;
  }
  return result;
}

}  // namespace fruitmesh::rig
