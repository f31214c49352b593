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
#include "fruitmesh/pipeline/strategy.hpp"
#include "fruitmesh/reconstruct/surface.hpp"
#include "fruitmesh/segment/segment.hpp"

namespace fruitmesh {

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
  /// tune and held collections", says why); mirror-hull is the paper's. Any pair of
  /// offered_strategies(); estimate_fruit refuses another.
  Strategy strategy;
  SegmentParams segment = estimate_segment_params();
  std::size_t smoothing_k = 20;  ///< fruit points moved onto the plane of their k neighbours
                                 ///< before the frame and hull (core/normals.hpp); 0 = off
  FrameParams frame;
  MirrorParams mirror;
  SilhouetteParams silhouette;  ///< the completion without a table (support none)
  RevolutionParams revolution;  ///< the fitted solid of the revolution method
  SurfaceParams surface;        ///< every surface strategy's rules, the hull's among them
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
  /// The strategy that made the surface: the one asked for, or mirror-hull where the default
  /// or the solid of revolution hands over (no table, an oblique view, a solid that cannot
  /// rest), or the surface alone for a cloud seen from all sides.
  Strategy strategy;
  std::vector<std::pair<std::string, double>> timings_ms;  ///< stage name -> milliseconds
};

/// Runs the chain on one cloud (camera frame, metres); the fruit is the object segment_fruit
/// picks (the largest on the cloud's median viewing ray, or the one `choice` frames). Throws
/// Error for a strategy outside offered_strategies(), for input the stages refuse (no plane,
/// nothing above it, too few fruit points, a region holding no object) and with the surface
/// strategy's failure reason when it made no closed surface (a degenerate hull among them).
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
