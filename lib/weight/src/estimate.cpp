#include "fruitmesh/weight/estimate.hpp"

#include <chrono>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/core/normals.hpp"

namespace fruitmesh {
namespace {

constexpr double kCubicMetresToCm3 = 1e6;

/// Times one stage into `timings`.
template <typename Stage>
auto timed(std::vector<std::pair<std::string, double>>& timings, const char* name, Stage&& stage) {
  const auto start = std::chrono::steady_clock::now();
  auto result = stage();
  timings.emplace_back(
      name,
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  return result;
}

Vec3 transform_point(const Mat4& T, const Vec3& p) {
  return T.topLeftCorner<3, 3>() * p + T.topRightCorner<3, 1>();
}

}  // namespace

VolumeMethod volume_method_from_name(const std::string& name) {
  if (name == "hull") return VolumeMethod::kHull;
  if (name == "mirror-hull") return VolumeMethod::kMirrorHull;
  throw Error("unknown method '" + name + "' (expected mirror-hull or hull)");
}

const char* volume_method_name(VolumeMethod method) {
  return method == VolumeMethod::kHull ? "hull" : "mirror-hull";
}

EstimateResult estimate_fruit(const PointCloud& camera_cloud, const EstimateParams& params) {
  EstimateResult result;
  auto& timings = result.timings_ms;
  const SegmentResult segment =
      timed(timings, "segment", [&] { return segment_fruit(camera_cloud, params.segment); });
  PointCloud fruit = segment.fruit;
  if (params.smoothing_k > 0) {
    // The segmentation's neighbour search serves when it went deep enough.
    fruit.points = timed(timings, "smooth", [&] {
      return params.smoothing_k - 1 <= segment.fruit_neighbors.k
                 ? smooth_to_local_planes(segment.fruit.points, segment.fruit_neighbors,
                                          params.smoothing_k)
                 : smooth_to_local_planes(KdTree(segment.fruit.points), params.smoothing_k);
    });
  }
  const FruitFrame frame = timed(timings, "frame", [&] {
    return compute_fruit_frame(fruit, segment.plane.plane, params.frame);
  });
  std::vector<Vec3> hull_input;
  if (params.method == VolumeMethod::kMirrorHull) {
    const MirrorResult mirror =
        timed(timings, "complete", [&] { return mirror_complete(frame, params.mirror); });
    result.completion_iterations = mirror.iterations;
    result.completion_converged = mirror.converged;
    result.completion_plane = mirror.plane == MirrorPlane::kRim ? "rim" : "paper";
    hull_input = mirror.completed.points;
  } else {
    hull_input = frame.cloud.points;
  }
  const HullResult hull =
      timed(timings, "hull", [&] { return convex_hull(hull_input, params.hull); });

  result.mesh_camera = hull.mesh;
  for (Vec3& v : result.mesh_camera.vertices) v = transform_point(frame.T_camera_fruit, v);
  result.watertight = hull.watertight;
  result.z_plane_m = frame.z_plane_m;
  result.aabb_min = frame.aabb_min;
  result.aabb_max = frame.aabb_max;
  result.points = segment.points;
  result.other_clusters = segment.other_clusters;

  FruitFeatures& f = result.features;
  f.volume_cm3 = hull.volume_m3 * kCubicMetresToCm3;
  f.depth_m = frame.origin_camera.z();
  const Vec3 extent = frame.aabb_max - frame.aabb_min;
  f.aabb_x_m = extent.x();
  f.aabb_y_m = extent.y();
  f.aabb_z_m = extent.z();
  f.height_m = frame.z_plane_m - frame.aabb_min.z();
  f.shape = timed(timings, "features",
                  [&] { return shape_descriptors(frame.cloud, frame.z_plane_m, f.depth_m); });
  return result;
}

}  // namespace fruitmesh
