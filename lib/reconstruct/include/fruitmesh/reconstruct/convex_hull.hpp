#pragma once
/// \file
/// The exact convex hull of a point set (paper 000, Sec. IV-C): CGAL's quickhull with exact
/// predicates, after a conservative cull of points that cannot be hull vertices.

#include <cstddef>
#include <vector>

#include "fruitmesh/core/mesh.hpp"
#include "fruitmesh/core/types.hpp"

namespace fruitmesh {

struct HullParams {
  /// Cull points that lie strictly inside the hull of a few extreme points before quickhull.
  /// It changes no output (the culled points cannot be hull vertices) and saves most of the
  /// time on dense clouds; off only to compare against the plain algorithm.
  bool cull_interior = true;
  /// [m] Before anything else, keep in each cube of this edge (a grid from the origin) only
  /// the point farthest from the points' centroid, the one most likely to be a hull vertex
  /// (core's voxel_thin, kOutermost).
  /// 0 keeps every point (the exact hull of the input). A dense scan's hull is mostly made of
  /// its own points, so quickhull's time follows the point count; a cell of 1 mm on a 15 mm
  /// fruit costs the volume a facet sagitta of about s^2 / (8 R), 0.2% (docs/pipeline.md).
  double thin_cell_m = 0.0;
};

struct HullResult {
  Mesh mesh;                     ///< closed, outward-oriented triangles; vertices are input points
  double volume_m3 = 0;          ///< enclosed volume (paper eq. 10), compensated sum
  std::size_t input_points = 0;  ///< points given
  std::size_t thinned_points = 0;    ///< points left after thinning (input_points without it)
  std::size_t candidate_points = 0;  ///< points left for quickhull after the cull
  bool watertight = false;           ///< closed, manifold and consistently oriented: always,
                                     ///< once a hull is returned (quickhull's sphere)
};

/// Convex hull of `points` (metres). Throws Error for fewer than four points, non-finite
/// coordinates, points that span no volume (all coplanar or collinear), or a negative or
/// non-finite thin_cell_m.
HullResult convex_hull(const std::vector<Vec3>& points, const HullParams& params = {});

}  // namespace fruitmesh
