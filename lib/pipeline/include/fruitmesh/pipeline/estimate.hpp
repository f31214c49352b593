#pragma once
/// \file
/// The main job of paper 000 end to end (Sec. IV): a camera-frame cloud of one fruit on a
/// plane in; the fruit segmented, its frame and box built, completed by mirroring, closed by
/// the convex hull, and measured; the features the weight models need out.

#include <string>
#include <utility>
#include <vector>

#include "fruitmesh/complete/mirror.hpp"
#include "fruitmesh/complete/revolution.hpp"
#include "fruitmesh/core/mesh.hpp"
#include "fruitmesh/core/point_cloud.hpp"
#include "fruitmesh/frame/fruit_frame.hpp"
#include "fruitmesh/pipeline/features.hpp"
#include "fruitmesh/reconstruct/convex_hull.hpp"
#include "fruitmesh/reconstruct/surface.hpp"
#include "fruitmesh/segment/segment.hpp"

namespace fruitmesh {

/// How the closed surface is made from the fruit's points: a strategy of
/// fruitmesh/reconstruct/surface.hpp, on the observed points alone or after the paper's mirror
/// completion (Sec. IV-B). docs/strategies.md compares them.
enum class VolumeMethod {
  kHull,               ///< convex hull of the observed points alone
  kMirrorHull,         ///< the paper: mirror completion, then the convex hull
  kAlpha,              ///< regularized alpha shape of the observed points
  kMirrorAlpha,        ///< mirror completion, then the alpha shape
  kWrap,               ///< alpha wrap of the observed points
  kMirrorWrap,         ///< mirror completion, then the alpha wrap
  kPoisson,            ///< Poisson reconstruction of the observed points
  kMirrorPoisson,      ///< mirror completion, then Poisson
  kAfront,             ///< advancing front of the observed points, holes filled
  kMirrorAfront,       ///< mirror completion, then the advancing front
  kHeightfield,        ///< the observed surface's columns down to the table plane
  kRevolution,         ///< a solid of revolution fitted to the observed surface, resting on the
                       ///< table (fruitmesh/complete/revolution.hpp); a standing fruit or one with
                       ///< no table falls back to mirror-hull's completions
  kHeightfieldScaled,  ///< the height field pressed toward the table by the fruit shape factor
                       ///< (kHeightfieldShapeFactor): the default; without a table, mirror-hull
};

/// Volume of a fruit lying on a table over the volume of its height field (the visible
/// surface's columns down to the table). 0.80 for any spheroid lying with its axis level, 0.88
/// for a cylinder; fruit lie between. This is the least-squares value over the tune collection
/// of docs/results.md (scripts/shape_factor.py measures it), a property of fruit shapes, not
/// of a sensor.
inline constexpr double kHeightfieldShapeFactor = 0.856;
/// The tune collection's views see their fruit at most 20 degrees off the table normal; beyond
/// 25 (a margin past what was measured) heightfield-scaled hands over to mirror-hull, whose
/// mirror covers the side an oblique camera cannot see (docs/pipeline.md, section 6d).
inline constexpr double kHeightfieldMaxTiltDeg = 25.0;

/// "hull", "mirror-hull", "alpha", "mirror-alpha", "wrap", "mirror-wrap", "poisson",
/// "mirror-poisson", "afront", "mirror-afront", "heightfield", "revolution",
/// "heightfield-scaled"; Error naming them otherwise.
VolumeMethod volume_method_from_name(const std::string& name);
const char* volume_method_name(VolumeMethod method);
/// Every method, in the order of the enum.
std::vector<VolumeMethod> all_volume_methods();
/// The surface strategy of a method, and whether the mirror completion runs first.
SurfaceMethod surface_method_of(VolumeMethod method);
bool uses_mirror_completion(VolumeMethod method);

/// The segmentation's defaults, with thinning at 0.7 mm: the SR300's spacing at 0.35 m, so
/// closer views (0.45 mm apart at 0.25 m) drop to it and cost what a 0.35 m view does, with the
/// same volumes (measured: docs/results.md).
inline SegmentParams estimate_segment_params() {
  SegmentParams params;
  params.thin_cell_m = 0.7e-3;
  return params;
}

struct EstimateParams {
  /// The default: the height field and the fruit shape factor (docs/results.md, "Accuracy on
  /// tune and held collections", says why); mirror-hull is the paper's.
  VolumeMethod method = VolumeMethod::kHeightfieldScaled;
  SegmentParams segment = estimate_segment_params();
  std::size_t smoothing_k = 20;  ///< fruit points moved onto the plane of their k neighbours
                                 ///< before the frame and hull (core/normals.hpp); 0 = off
  FrameParams frame;
  MirrorParams mirror;
  SilhouetteParams silhouette;  ///< the completion without a table (support none)
  RevolutionParams revolution;  ///< the fitted solid of the revolution method
  /// 2 mm cells: a faster hull for volumes a fraction of a percent lower. No interior cull:
  /// after thinning the completed shell has few points inside its hull, so the cull costs
  /// more than it saves (both measured in docs/results.md, "Measured choices in the code").
  HullParams hull{.cull_interior = false, .thin_cell_m = 2.0e-3};
  SurfaceParams surface;  ///< the other strategies' rules (all relative to the point spacing)
};

struct EstimateResult {
  FruitFeatures features;        ///< volume, depth, box and shape descriptors
  Mesh mesh_camera;              ///< the closed fruit surface, camera frame, outward
  bool watertight = false;       ///< mesh_camera is closed, manifold and oriented
  bool on_table = true;          ///< a table carried the fruit (SegmentParams::support)
  double z_plane_m = 0;          ///< the plane's z in the fruit frame (> 0); NaN without table
  Vec3 aabb_min = Vec3::Zero();  ///< observed cloud's AABB in the fruit frame, metres
  Vec3 aabb_max = Vec3::Zero();
  SegmentCounts points;                    ///< input, plane, fruit point counts
  std::size_t other_clusters = 0;          ///< objects above the table besides the fruit
  std::vector<std::size_t> other_points;   ///< their point counts, largest first
  std::vector<std::size_t> fruit_indices;  ///< the fruit's points' indices in the input cloud
  Vec3 centroid_camera = Vec3::Zero();     ///< the fruit cloud's centroid, camera frame
  int completion_iterations = 0;  ///< bisection steps of the mirror completion (0 for hull)
  bool completion_converged = true;
  /// The completion: the mirror plane "paper" (eq. 9), "rim" (a standing fruit) or
  /// "silhouette" (no table: the widest ring of the silhouette seen along the viewing ray);
  /// "revolution" (the fitted solid); "all-sides" (none needed: the cloud was seen from all
  /// sides, SegmentResult::coverage); or "none".
  std::string completion_plane = "none";
  /// The method that made the surface: the one asked for, or mirror-hull where the default
  /// hands over (no table, an oblique view).
  VolumeMethod method = VolumeMethod::kHeightfieldScaled;
  std::vector<std::pair<std::string, double>> timings_ms;  ///< stage name -> milliseconds
};

/// Runs the chain on one cloud (camera frame, metres); the fruit is the object segment_fruit
/// picks (the largest on the cloud's median viewing ray, or the one `choice` frames). Throws
/// Error for input the stages refuse (no plane, nothing above it, too few fruit points, a
/// region holding no object, a degenerate hull) and, for the strategies other than the hull,
/// with the strategy's failure reason when it made no closed surface.
EstimateResult estimate_fruit(const PointCloud& camera_cloud, const EstimateParams& params = {},
                              const ObjectChoice& choice = {});

/// One object of a scene: its estimate, or why the chain could not close it (then `result`
/// holds only its point counts, indices and centroid).
struct ObjectEstimate {
  bool ok = false;
  std::string error;
  EstimateResult result;
};

/// Every object above the table (segment_objects: at least min_fruit_points points, largest
/// first), each through the rest of the chain. Throws Error as segment_objects does; an object
/// the later stages refuse is an entry with its error.
struct SceneEstimate {
  std::vector<ObjectEstimate> objects;
  std::vector<std::pair<std::string, double>> timings_ms;  ///< the shared segmentation
};
SceneEstimate estimate_objects(const PointCloud& camera_cloud, const EstimateParams& params = {});

/// estimate_objects on a depth frame, its table thinned in the image (segment_frame_objects):
/// the objects, and the points they index with each point's pixel.
struct FrameEstimate {
  SceneEstimate scene;
  DepthCloud cloud;
};
FrameEstimate estimate_frame_objects(const DepthImage& depth, const EstimateParams& params = {},
                                     const ColorImage* color = nullptr,
                                     const std::string& color_name = {});

}  // namespace fruitmesh
