#pragma once
/// \file
/// Veil points: the flying pixels a depth camera leaves along depth edges, where one pixel's
/// footprint mixes the fruit's rim and the table behind it and reports a depth in between.
/// They hang from the fruit's silhouette toward the table in a sheet that runs along the
/// viewing rays, so their surface normal is nearly perpendicular to the ray; a real surface
/// seen that edge-on returns too little light to be measured. The filter is PCL's
/// ShadowPoints criterion.

#include <cstddef>
#include <vector>

#include "fruitmesh/core/kdtree.hpp"
#include "fruitmesh/core/normals.hpp"
#include "fruitmesh/core/point_cloud.hpp"

namespace fruitmesh {

struct VeilParams {
  double max_incidence_deg = 80.0;  ///< [deg] remove points whose normal is further than this
                                    ///< from the viewing ray: depth cameras lose the surface
                                    ///< from about 70-85 degrees, and veil sheets sit at ~90;
                                    ///< 90 turns the filter off
  std::size_t k = 20;               ///< neighbours for the normal, the point included
                                    ///< (core/normals.hpp): the smoothing's 20, so that one
                                    ///< plane fit per point serves both (segment.hpp's
                                    ///< fruit_planes). 12 (two pixel rings) gave the same
                                    ///< accuracy on the 420-view set (docs/results.md)
};

struct VeilResult {
  std::vector<std::size_t> kept;  ///< indices of the points kept, increasing
  std::size_t removed = 0;
  std::vector<LocalPlane> planes;  ///< the plane fitted at each input point, whose normal
                                   ///< decided; empty when the filter did not run
};

/// Removes veil points from a camera-frame cloud (camera at the origin). Clouds of fewer than
/// k points are returned whole. Throws Error for max_incidence_deg outside (0, 90].
VeilResult remove_veil_points(const PointCloud& cloud, const VeilParams& params = {});

/// The same with normals from precomputed neighbourhoods (core's knn_lists over the cloud's
/// points: each normal from the point and the first k - 1 of its row).
VeilResult remove_veil_points(const PointCloud& cloud, const NeighborLists& lists,
                              const VeilParams& params = {});

}  // namespace fruitmesh
