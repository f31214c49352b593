#include "fruitmesh/segment/veil.hpp"

#include <cmath>
#include <numbers>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/normals.hpp"

namespace fruitmesh {

VeilResult remove_veil_points(const PointCloud& cloud, const VeilParams& params) {
  if (params.max_incidence_deg == 90 || cloud.size() < params.k) {
    return remove_veil_points(cloud, NeighborLists{}, params);
  }
  return remove_veil_points(cloud, knn_lists(cloud.points, params.k - 1), params);
}

VeilResult remove_veil_points(const PointCloud& cloud, const NeighborLists& lists,
                              const VeilParams& params) {
  if (!(params.max_incidence_deg > 0) || !(params.max_incidence_deg <= 90)) {
    throw Error("veil filter: max_incidence_deg must lie in (0, 90]");
  }
  VeilResult result;
  if (params.max_incidence_deg == 90 || cloud.size() < params.k) {
    for (std::size_t i = 0; i < cloud.size(); ++i) result.kept.push_back(i);
    return result;
  }
  result.planes = fit_local_planes(cloud.points, lists, params.k);
  const double min_cosine = std::cos(params.max_incidence_deg * std::numbers::pi / 180.0);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    // |n . p| / |p|: the cosine of the incidence angle, whichever way the normal points. A
    // neighbourhood without a plane counts as seen head-on, as core's normals face the viewer.
    const LocalPlane& plane = result.planes[i];
    const double cosine =
        plane.planar ? std::abs(plane.normal.dot(cloud.points[i])) / cloud.points[i].norm() : 1.0;
    if (cosine >= min_cosine) {
      result.kept.push_back(i);
    } else {
      ++result.removed;
    }
  }
  return result;
}

}  // namespace fruitmesh
