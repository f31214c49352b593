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
  const std::vector<Vec3> normals = estimate_normals(cloud.points, lists, {.k = params.k});
  const double min_cosine = std::cos(params.max_incidence_deg * std::numbers::pi / 180.0);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    // The normal faces the camera, so n . (-p) / |p| is the cosine of the incidence angle.
    const double cosine = -normals[i].dot(cloud.points[i]) / cloud.points[i].norm();
    if (cosine >= min_cosine) {
      result.kept.push_back(i);
    } else {
      ++result.removed;
    }
  }
  return result;
}

}  // namespace fruitmesh
