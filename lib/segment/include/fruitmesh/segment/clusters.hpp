#pragma once
/// \file
/// Euclidean clustering: connected components of the graph linking points closer than a
/// tolerance: union-find over a grid of cells whose diagonal is the tolerance, so that each
/// cell's points are linked among themselves and only points of nearby cells are compared
/// (a kd-tree's region growing when the grid would be too fine).

#include <cstddef>
#include <limits>
#include <vector>

#include "fruitmesh/core/point_cloud.hpp"

namespace fruitmesh {

struct ClusterParams {
  double tolerance_m = 0.005;   ///< [m] link distance: ~5 pixel pitches of a 640x480 SR300
                                ///< depth image at 0.45 m (~1 mm/pixel), so steep fruit flanks
                                ///< stay connected while fruits that do not touch separate
  std::size_t min_points = 10;  ///< smaller components are debris (the plane's noise tail,
                                ///< flying pixels), dropped
  std::size_t max_points = std::numeric_limits<std::size_t>::max();  ///< larger ones dropped
};

struct ClusterResult {
  std::vector<std::vector<std::size_t>> clusters;  ///< point indices, each list increasing;
                                                   ///< largest cluster first (ties: lowest index)
  std::size_t unclustered = 0;  ///< points in components outside [min_points, max_points]
};

/// Throws Error if tolerance_m is not positive and finite.
ClusterResult euclidean_clusters(const PointCloud& cloud, const ClusterParams& params = {});

}  // namespace fruitmesh
