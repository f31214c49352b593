#include "fruitmesh/pipeline/estimate.hpp"

#include <limits>
#include <numbers>
#include <utility>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/core/normals.hpp"
#include "fruitmesh/core/stopwatch.hpp"

namespace fruitmesh {
namespace {

constexpr double kCubicMetresToCm3 = 1e6;

/// With nothing under the object, the frame is built on a virtual plane perpendicular to the
/// viewing ray through the fruit's centroid, this far behind it: the fruit frame's z then runs
/// along that ray away from the camera, as it runs toward the table otherwise, and the plane
/// touches nothing (a metre is beyond any fruit).
constexpr double kViewingPlaneBehindM = 1.0;

/// Neighbours of each local plane whose normals are oriented over a cloud seen from all sides:
/// the smoothing's and the veil filter's 20.
constexpr std::size_t kAllSidesNormalNeighbours = 20;

Vec3 centroid_of(const PointCloud& cloud) {
  Vec3 sum = Vec3::Zero();
  for (const Vec3& p : cloud.points) sum += p;
  return sum / static_cast<double>(cloud.size());
}

Plane viewing_plane(const PointCloud& fruit) {
  const Vec3 centroid = centroid_of(fruit);
  const Vec3 ray = centroid.normalized();
  Plane plane;
  plane.normal = -ray;  // toward the camera, as fit_plane orients a table
  plane.d_m = ray.dot(centroid) + kViewingPlaneBehindM;
  return plane;
}

/// The default's height field needs the top of every column in view: with nothing under the
/// fruit, or seen more obliquely than the tune collection's views were (kHeightfieldMaxTiltDeg
/// between the ray to the fruit and the table normal), the paper's chain closes it instead,
/// which mirrors the hidden side (docs/pipeline.md, section 6d).
/// A cloud seen from all sides needs no completion: a strategy closes it as it is, the
/// mirror's strategies without their mirror, and the default and the solid of revolution by
/// Poisson's surface, which passes through the middle of the noise where the hull and the
/// alpha shape wrap its outside (docs/pipeline.md, "Seen from all sides").
Strategy effective_strategy(const Strategy& asked, bool on_table, const Vec3& viewpoint,
                            bool all_sides) {
  if (all_sides) {
    const bool fitted =
        asked.completion == Completion::kRevolution || asked.completion == Completion::kShapeFactor;
    return fitted ? Strategy{SurfaceMethod::kPoisson, Completion::kNone}
                  : Strategy{asked.surface, Completion::kNone};
  }
  if (asked.completion != Completion::kShapeFactor) return asked;
  const Strategy paper{SurfaceMethod::kHull, Completion::kMirror};
  if (!on_table) return paper;
  const double cos_tilt = -viewpoint.normalized().z();  // the ray -viewpoint against +z
  return cos_tilt < std::cos(kHeightfieldMaxTiltDeg * std::numbers::pi / 180.0) ? paper : asked;
}

/// Error for a strategy outside offered_strategies(), before any work.
void require_offered(const Strategy& strategy) { static_cast<void>(strategy_name(strategy)); }

/// The chain after segmentation: smoothing, frame, completion, surface, measures.
EstimateResult estimate_segmented(const SegmentResult& segment, const EstimateParams& params,
                                  Timings prior_timings) {
  EstimateResult result;
  result.timings_ms = std::move(prior_timings);
  auto& timings = result.timings_ms;
  PointCloud fruit = segment.fruit;  // smoothing moves the points, keeping colours and normals
  if (params.smoothing_k > 0) {
    // The segmentation's planes serve when they span the smoothing's neighbourhoods, else its
    // neighbour search when it went deep enough.
    fruit.points = timed(timings, "smooth", [&] {
      if (!segment.fruit_planes.empty() && params.segment.veil.k == params.smoothing_k) {
        return project_onto_planes(segment.fruit.points, segment.fruit_planes);
      }
      return params.smoothing_k - 1 <= segment.fruit_neighbors.k
                 ? smooth_to_local_planes(segment.fruit.points, segment.fruit_neighbors,
                                          params.smoothing_k)
                 : smooth_to_local_planes(KdTree(segment.fruit.points), params.smoothing_k);
    });
  }
  // The solid of revolution starts from the axis its surface normals meet: the segmentation's
  // local planes give them.
  if (params.strategy.completion == Completion::kRevolution && !fruit.has_normals() &&
      segment.fruit_planes.size() == fruit.size()) {
    fruit.normals.reserve(fruit.size());
    for (const LocalPlane& plane : segment.fruit_planes) fruit.normals.push_back(plane.normal);
  }
  if (!segment.on_table && params.strategy.surface == SurfaceMethod::kHeightfield &&
      params.strategy.completion == Completion::kNone) {
    throw Error("heightfield needs a table under the fruit (support none: use mirror-hull)");
  }
  const Plane plane = segment.on_table ? segment.plane.plane : viewing_plane(fruit);
  const FruitFrame frame =
      timed(timings, "frame", [&] { return compute_fruit_frame(fruit, plane, params.frame); });
  // The surface's input in the fruit frame: the plane is z = z_plane_m, normal +z.
  FruitPoints input;
  input.table_normal = Vec3::UnitZ();
  input.table_offset_m = frame.z_plane_m;
  const Mat3 R = frame.T_camera_fruit.topLeftCorner<3, 3>();
  input.viewpoint = -R.transpose() * frame.T_camera_fruit.topRightCorner<3, 1>();
  const bool all_sides = segment.coverage.all_sides;
  const Strategy strategy =
      effective_strategy(params.strategy, segment.on_table, input.viewpoint, all_sides);
  result.strategy = strategy;
  Mesh mesh;
  double volume_m3 = 0;
  bool closed = false;
  // The solid of revolution makes the mirror completion first: its standing rule tells a fruit
  // the solid cannot model, and the mirror closes the fruit when the solid cannot rest.
  if (strategy.completion == Completion::kMirror ||
      strategy.completion == Completion::kRevolution) {
    // With nothing under it, the hidden half mirrors the visible one about the silhouette
    // rim's widest ring (docs/pipeline.md, "No table").
    const MirrorResult mirror = timed(timings, "complete", [&] {
      return segment.on_table ? mirror_complete(frame, params.mirror)
                              : silhouette_mirror_complete(frame.cloud, params.silhouette);
    });
    result.completion_iterations = mirror.iterations;
    result.completion_converged = mirror.converged;
    result.completion_plane = !segment.on_table                   ? "silhouette"
                              : mirror.plane == MirrorPlane::kRim ? "rim"
                                                                  : "paper";
    input.points = mirror.completed.points;
    input.observed = mirror.original_points;
    input.mirror_normal = mirror.plane_normal;
    // The solid of revolution models a fruit lying on the table; the mirror's standing rule
    // tells a standing one (docs/pipeline.md, section 6c).
    if (strategy.completion == Completion::kRevolution && segment.on_table &&
        mirror.plane == MirrorPlane::kPaper) {
      RevolutionFit fit = timed(timings, "revolution", [&] {
        return fit_revolution(frame.cloud, frame.z_plane_m, -input.viewpoint, params.revolution);
      });
      // A solid that cannot rest on the table within the aspect bracket is no estimate: the
      // mirror completion, already made for the standing test, closes the fruit instead.
      if (fit.contact) {
        result.completion_plane = "revolution";
        result.completion_iterations = fit.evaluations;
        volume_m3 = fit.volume_m3;
        mesh = std::move(fit.mesh);
        const MeshTopology topology = analyze_topology(mesh);
        result.watertight = topology.closed && topology.manifold && topology.oriented;
        closed = true;
      }
    }
    if (!closed) result.strategy.completion = Completion::kMirror;
  } else {
    input.points = frame.cloud.points;
  }
  if (all_sides) {
    result.completion_plane = "all-sides";
    // No one viewpoint faces every point: Poisson takes normals oriented over the surface.
    if (strategy.surface == SurfaceMethod::kPoisson) {
      input.normals = timed(timings, "normals", [&] {
        return outward_normals(input.points, kAllSidesNormalNeighbours);
      });
    }
  }
  if (closed) {
    // The fitted solid is the surface.
  } else {
    SurfaceResult surface = timed(timings, surface_method_name(strategy.surface), [&] {
      return reconstruct_surface(strategy.surface, input, params.surface);
    });
    if (!surface.ok) throw Error(surface.failure);
    mesh = std::move(surface.mesh);
    volume_m3 = surface.volume_m3;
    result.watertight = surface.watertight;
  }
  if (strategy.completion == Completion::kShapeFactor) {
    // Pressed toward the table: the footprint and the contact stay, every column shortens by
    // the shape factor, and so does the volume.
    for (Vec3& v : mesh.vertices) {
      v.z() = frame.z_plane_m - kHeightfieldShapeFactor * (frame.z_plane_m - v.z());
    }
    volume_m3 *= kHeightfieldShapeFactor;
  }

  result.mesh_camera = transform_mesh(std::move(mesh), frame.T_camera_fruit);
  result.on_table = segment.on_table;
  result.z_plane_m = segment.on_table ? frame.z_plane_m : std::numeric_limits<double>::quiet_NaN();
  result.aabb_min = frame.aabb_min;
  result.aabb_max = frame.aabb_max;
  result.points = segment.points;
  result.other_clusters = segment.other_clusters;
  result.other_points = segment.other_points;
  result.fruit_indices = segment.fruit_indices;
  result.centroid_camera = frame.origin_camera;

  FruitFeatures& f = result.features;
  f.volume_cm3 = volume_m3 * kCubicMetresToCm3;
  f.depth_m = frame.origin_camera.z();
  const Vec3 extent = frame.aabb_max - frame.aabb_min;
  f.aabb_x_m = extent.x();
  f.aabb_y_m = extent.y();
  f.aabb_z_m = extent.z();
  // Without a table the height is the visible depth extent (there is no plane to measure to).
  f.height_m = segment.on_table ? frame.z_plane_m - frame.aabb_min.z() : extent.z();
  f.shape = timed(timings, "features",
                  [&] { return shape_descriptors(frame.cloud, frame.z_plane_m, f.depth_m); });
  return result;
}

}  // namespace

EstimateResult estimate_fruit(const PointCloud& camera_cloud, const EstimateParams& params,
                              const ObjectChoice& choice) {
  require_offered(params.strategy);
  Timings timings;
  const SegmentResult segment = timed(
      timings, "segment", [&] { return segment_fruit(camera_cloud, params.segment, choice); });
  return estimate_segmented(segment, params, std::move(timings));
}

namespace {

/// Each object of `segments` through the rest of the chain, into `scene`.
void estimate_segments(const std::vector<SegmentResult>& segments, const EstimateParams& params,
                       SceneEstimate& scene) {
  for (const SegmentResult& segment : segments) {
    ObjectEstimate object;
    try {
      object.result = estimate_segmented(segment, params, {});
      object.ok = true;
    } catch (const Error& e) {
      // One object the chain cannot close (a sliver at the image border, a flat box lid) is
      // that object's error, not the frame's.
      object.error = e.what();
      object.result.points = segment.points;
      object.result.fruit_indices = segment.fruit_indices;
      object.result.centroid_camera = centroid_of(segment.fruit);
    }
    scene.objects.push_back(std::move(object));
  }
}

}  // namespace

SceneEstimate estimate_objects(const PointCloud& camera_cloud, const EstimateParams& params) {
  require_offered(params.strategy);
  SceneEstimate scene;
  const std::vector<SegmentResult> segments = timed(
      scene.timings_ms, "segment", [&] { return segment_objects(camera_cloud, params.segment); });
  estimate_segments(segments, params, scene);
  return scene;
}

FrameEstimate estimate_frame_objects(const DepthImage& depth, const EstimateParams& params,
                                     const ColorImage* color, const std::string& color_name) {
  require_offered(params.strategy);
  FrameEstimate frame;
  FrameObjects segmented = timed(frame.scene.timings_ms, "segment", [&] {
    return segment_frame_objects(depth, params.segment, color, color_name);
  });
  estimate_segments(segmented.objects, params, frame.scene);
  frame.cloud = std::move(segmented.cloud);
  return frame;
}

}  // namespace fruitmesh
