#pragma once
/// \file
/// The whole segmentation stage of paper 000 (Sec. IV-A): placement plane, the points above it,
/// statistical outlier removal, and Euclidean clustering to pick the fruit.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/core/point_cloud.hpp"
#include "fruitmesh/segment/clusters.hpp"
#include "fruitmesh/segment/coverage.hpp"
#include "fruitmesh/segment/outliers.hpp"
#include "fruitmesh/segment/plane.hpp"
#include "fruitmesh/segment/veil.hpp"

namespace fruitmesh {

/// What the object rests on.
enum class Support {
  kAuto,   ///< the table when a placement plane is found that hides what lies behind it (fewer
           ///< points beyond its noise band on the far side than on the near side) and is seen
           ///< around the fruit (on two sides of its image at least), none otherwise: a plane
           ///< found on the fruit itself, as in a tight crop of a hanging fruit, is not a table
  kTable,  ///< a table: no placement plane is an error
  kNone,   ///< nothing (a fruit hanging on its plant, an already segmented crop): every point
           ///< of the cloud is a candidate object point, and no plane is fitted
};

/// "auto", "table", "none"; Error naming them otherwise.
Support support_from_name(const std::string& name);

struct SegmentParams {
  Support support = Support::kAuto;   ///< what the object rests on
  PlaneParams plane;                  ///< placement-plane fit
  double margin_sigma = 3.0;          ///< a point belongs to the fruit side when it lies more than
                                      ///< max(margin_sigma * sigma, margin_floor_m) above the plane
                                      ///< toward the camera: the plane's own noise band
  double margin_floor_m = 0.002;      ///< [m] floor of that margin, for near-noiseless planes
  double thin_cell_m = 0.0;           ///< [m] > 0: the points above the plane are thinned to
                                      ///< one per cube of this edge (the one nearest the cell's
                                      ///< mean) before outlier removal, whose cost and the
                                      ///< later stages' follow the point count; 0 keeps all
  OutlierParams outliers;             ///< statistical outlier removal (eqs. 1-3)
  VeilParams veil;                    ///< flying-pixel removal after it
  CoverageParams coverage;            ///< with no table: was the cloud seen from all sides?
                                      ///< Then it is not one camera's, and has no flying
                                      ///< pixels to remove: the veil filter is off
  ClusterParams clusters;             ///< Euclidean clustering of what survives
  std::size_t neighbors_k = 20;       ///< neighbours searched per point above the plane, at
                                      ///< least: the filters take theirs from this one search,
                                      ///< and fruit_neighbors keeps them for smoothing (k = 20
                                      ///< there needs 19 others)
  std::size_t min_fruit_points = 50;  ///< a cluster needs this many points to be the fruit,
                                      ///< and none reaching it is an error: the frame's PCA
                                      ///< and the hull need a populated surface
};

/// Which object of the scene is the fruit, when the user framed it.
struct ObjectChoice {
  /// Per input point, non-zero when it lies in the region or mask the user gave; empty when
  /// the user gave none. The fruit is then the object with the most such points.
  std::vector<std::uint8_t> eligible;
  /// True for a mask (it outlines the fruit: the fruit is the chosen object's points inside
  /// it, which separates touching neighbours), false for a region (it frames the fruit: the
  /// whole object, parts outside the frame included).
  bool only_eligible_points = false;
};

/// Point counts of the stage (docs/cli.md's `points` object uses input, plane, fruit).
struct SegmentCounts {
  std::size_t input = 0;             ///< points in the input cloud
  std::size_t plane = 0;             ///< plane inliers
  std::size_t above = 0;             ///< points above the plane by more than the margin
  std::size_t thinned = 0;           ///< of those, left after thinning (= above without it)
  std::size_t outliers_removed = 0;  ///< removed by the statistical filter
  std::size_t veil_removed = 0;      ///< removed as veil points (flying pixels)
  std::size_t fruit = 0;             ///< points of the chosen cluster
};

struct SegmentResult {
  PointCloud fruit;                        ///< the fruit's points, camera frame (normals and
                                           ///< colours carried over when the input has them)
  std::vector<std::size_t> fruit_indices;  ///< their indices in the input cloud, increasing
  NeighborLists fruit_neighbors;           ///< per fruit point, the fruit points among its
                                           ///< nearest above the plane (indices into `fruit`)
  std::vector<LocalPlane> fruit_planes;    ///< per fruit point, the plane of itself and its
                                           ///< first veil.k - 1 fruit_neighbors: the veil
                                           ///< filter's own fit where none of those points was
                                           ///< removed after it, a new fit elsewhere; empty when
                                           ///< the veil filter did not run
  bool on_table = true;                    ///< a placement plane was fitted (Support)
  Coverage coverage;                       ///< with no table, the cloud's coverage from the
                                           ///< camera (view_coverage); all_sides false else
  PlaneResult plane;                       ///< the placement plane (normal toward the camera);
                                           ///< default when !on_table
  SegmentCounts points;                    ///< counts at each step
  double margin_m = 0.0;                   ///< height above the plane used to cut
  std::size_t other_clusters = 0;          ///< clusters found besides the fruit
  std::vector<std::size_t> other_points;   ///< their point counts, largest first
  double fruit_ray_distance_m = 0.0;       ///< closest approach of the cloud's median viewing
                                           ///< ray to the fruit's points (0 when it hits it)
};

/// Segments the fruit from a camera-frame cloud of one fruit or several objects on a plane
/// (or, by params.support, with no plane: then every point is above it).
/// Without a choice the fruit is, of the clusters of at least min_fruit_points points, the
/// largest that the cloud's median viewing ray passes within the clustering tolerance of (the
/// object the camera or the crop was pointed at), or the nearest to that ray when it hits none;
/// on a table, among the clusters the cloud holds whole first (none of their points within 1%
/// of the cloud's image extent of one to three of its sides: a crop's edge cuts neighbours,
/// not the fruit), among all when every cluster is cut.
/// The median viewing ray is the per-axis median of the points' directions x/z and y/z: a crop
/// centred on a fruit has it there, however the crop sits in the image. With a choice, the
/// largest object by its eligible points (ObjectChoice). Throws Error (one line) when no plane
/// is found ("no placement plane"), nothing above the plane survives as a cluster ("no points
/// above the placement plane"), no cluster has min_fruit_points points ("too few fruit
/// points"), or the choice selects none ("no object in the region").
SegmentResult segment_fruit(const PointCloud& cloud, const SegmentParams& params = {},
                            const ObjectChoice& choice = {});

/// Every object above the plane with at least min_fruit_points points, largest first, each
/// segmented as segment_fruit segments the fruit (its other_clusters and other_points count
/// the rest), except that their plane.inliers are left empty (points.plane counts them): a
/// frame's table holds a million, which each object would copy. Throws as segment_fruit does, "too
/// few fruit points" when no object is that big.
std::vector<SegmentResult> segment_objects(const PointCloud& cloud,
                                           const SegmentParams& params = {});

/// A depth frame's objects, segmented with the table thinned in the image.
struct FrameObjects {
  /// The points segmented, each with its pixel: where a table was found, the pixels of a grid
  /// of every 4th column and row and every other pixel not in the table's noise band (the
  /// objects, what lies behind the table); else the whole frame. Objects' indices refer to it.
  DepthCloud cloud;
  std::vector<SegmentResult> objects;  ///< as segment_objects gives them
  std::size_t frame_points = 0;        ///< pixels with depth in the frame (points.input)
  bool table_thinned = false;          ///< the table was left out off the grid
};

/// segment_objects on a depth frame without back-projecting its table: the placement plane
/// and its noise band are fitted on the grid of every 4th pixel (the image's own even sample),
/// and of the pixels off that grid only those outside the band become points, so every point
/// above the table is there as in the whole cloud, and the table, most of a frame, costs one
/// test a pixel. The plane's inliers (SegmentCounts::plane) are the grid's. When the grid
/// holds no plane, or kAuto finds more behind it than in front (not a table), or for
/// Support::kNone, the whole frame's cloud is segmented instead. `color`, aligned with the
/// depth, colours the points (Error naming `color_name` when its size differs). Throws as
/// segment_objects does.
FrameObjects segment_frame_objects(const DepthImage& depth, const SegmentParams& params = {},
                                   const ColorImage* color = nullptr,
                                   const std::string& color_name = {});

/// The points of `cloud` at `indices`, with their normals and colours when present.
/// Throws Error if an index is out of range.
PointCloud select_points(const PointCloud& cloud, const std::vector<std::size_t>& indices);

}  // namespace fruitmesh
