#include "fruitmesh/grade/view.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh {
namespace {

/// A depth silhouette's edge is within a few pixels of the true outline; 4 pixels of band
/// holds it at grading distances with table to spare for Otsu's two classes.
constexpr int kEdgeBandPx = 4;
constexpr double kEdgeAreaRatio = 1.25;

void check_sizes(const GradeInput& in) {
  const auto same = [&](int w, int h, const char* what) {
    if (w != in.rgb.width || h != in.rgb.height) {
      throw Error(std::string(what) + " is " + std::to_string(w) + "x" + std::to_string(h) +
                  " but the colour image " + std::to_string(in.rgb.width) + "x" +
                  std::to_string(in.rgb.height));
    }
  };
  if (in.depth) same(in.depth->intrinsics.width, in.depth->intrinsics.height, "the depth image");
  if (in.mask) same(in.mask->width, in.mask->height, "the mask");
}

/// Millimetres per pixel at the fruit: the closed surface's mid-depth (where a lying fruit's
/// outline is) over the geometric mean of the focal lengths.
double mm_per_px_at(const Mesh& mesh, const Intrinsics& k) {
  double lo = mesh.vertices.front().z(), hi = lo;
  for (const Vec3& p : mesh.vertices) {
    lo = std::min(lo, p.z());
    hi = std::max(hi, p.z());
  }
  return 0.5 * (lo + hi) * 1e3 / std::sqrt(k.fx * k.fy);
}

/// The fruit's outline on the colour image near its depth silhouette: Otsu's threshold in a
/// band kEdgeBandPx wide around it. A depth camera's edges are soft (a pixel or two of flying
/// or fattened depth, docs/rig.md); the colour image's are sharp. The depth silhouette stays
/// when the colour one is not the same fruit (area off by more than kEdgeAreaRatio either way:
/// a fruit the colour of its ground, or a neighbour inside the band).
std::pair<Silhouette, int> colour_edges(const ColorImage& rgb, const Silhouette& depth) {
  const Silhouette band = dilated(depth, kEdgeBandPx);
  try {
    ThresholdResult t = threshold_silhouette(rgb, ThresholdSpec{.otsu = true, .level = 0}, &band);
    const double ratio =
        static_cast<double>(t.silhouette.area_px()) / static_cast<double>(depth.area_px());
    if (ratio > 1.0 / kEdgeAreaRatio && ratio < kEdgeAreaRatio)
      return {std::move(t.silhouette), t.level};
  } catch (const Error&) {
  }
  return {depth, -1};
}

GradedFruit from_estimate(const GradeInput& in, const DepthCloud& cloud, const EstimateResult& r,
                          int label) {
  std::vector<std::uint32_t> pixels;
  pixels.reserve(r.fruit_indices.size());
  for (std::size_t i : r.fruit_indices) pixels.push_back(cloud.pixels[i]);
  GradedFruit out;
  const double scale = mm_per_px_at(r.mesh_camera, in.depth->intrinsics);
  const Silhouette depth_silhouette = silhouette_from_pixels(in.rgb.width, in.rgb.height, pixels);
  const auto [silhouette, level] = colour_edges(in.rgb, depth_silhouette);
  out.grade =
      grade_fruit(in.rgb, silhouette, level, shape_features(r.mesh_camera), scale, in.frequency);
  out.volume_3d_cm3 = r.features.volume_cm3;
  out.centroid_camera = r.centroid_camera;
  out.label = label;
  return out;
}

/// The shape of an image-only fruit: length and width from the silhouette, the thickness
/// taken equal to the width (a fruit of revolution lying on its side).
std::optional<ShapeFeatures> image_shape(const ImageFeatures& f, std::optional<double> mm_per_px) {
  if (!mm_per_px) return std::nullopt;
  const double length = f.length_px * *mm_per_px * 1e-3, width = f.width_px * *mm_per_px * 1e-3;
  return shape_features(length, width, width);
}

GradedFruit from_silhouette(const GradeInput& in, Silhouette s, int threshold, int label) {
  GradedFruit out;
  out.grade =
      grade_fruit(in.rgb, std::move(s), threshold, std::nullopt, in.mm_per_px, in.frequency);
  out.grade.shape = image_shape(out.grade.image, in.mm_per_px);
  out.label = label;
  return out;
}

}  // namespace

GradedFruit grade_view(const GradeInput& in, const EstimateParams& params) {
  check_sizes(in);
  if (in.depth) {
    const DepthCloud cloud = depth_to_cloud_with_pixels(*in.depth);
    ObjectChoice choice;
    if (in.mask) {
      choice.eligible.resize(cloud.pixels.size());
      std::size_t eligible = 0;
      for (std::size_t i = 0; i < cloud.pixels.size(); ++i) {
        const std::uint16_t l = in.mask->labels[cloud.pixels[i]];
        eligible += choice.eligible[i] = in.label ? l == *in.label : l != 0;
      }
      if (eligible == 0) throw Error("no pixel with depth in the mask");
      choice.only_eligible_points = true;
    }
    return from_estimate(in, cloud, estimate_fruit(cloud.cloud, params, choice),
                         in.label.value_or(0));
  }
  if (in.mask)
    return from_silhouette(in, silhouette_from_labels(*in.mask, in.label), -1,
                           in.label.value_or(0));
  ThresholdResult t = threshold_silhouette(in.rgb, in.threshold);
  return from_silhouette(in, std::move(t.silhouette), t.level, 0);
}

std::vector<GradedFruit> grade_view_all(const GradeInput& in, const EstimateParams& params) {
  check_sizes(in);
  std::vector<GradedFruit> out;
  if (in.depth) {
    // The frame's objects as estimate --all finds them (its table thinned in the image).
    const FrameEstimate frame = estimate_frame_objects(*in.depth, params);
    for (const ObjectEstimate& object : frame.scene.objects) {
      if (object.ok) out.push_back(from_estimate(in, frame.cloud, object.result, 0));
    }
    return out;
  }
  if (!in.mask) throw Error("grading every fruit needs depth or an instance mask");
  const std::set<std::uint16_t> labels(in.mask->labels.begin(), in.mask->labels.end());
  for (std::uint16_t l : labels) {
    if (l != 0) out.push_back(from_silhouette(in, silhouette_from_labels(*in.mask, l), -1, l));
  }
  return out;
}

}  // namespace fruitmesh
