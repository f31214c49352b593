#pragma once
// The input check every completion of a fruit resting on a plane shares (mirror.cpp,
// revolution.cpp): a consistent fruit-frame cloud of at least `min_points` finite points with
// the placement plane z = z_plane below its top.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/point_cloud.hpp"

namespace fruitmesh::detail {

/// Error naming `who` unless the cloud qualifies; returns its top, the smallest z.
inline double check_resting_cloud(const PointCloud& cloud, double z_plane_m, std::size_t min_points,
                                  const char* who) {
  cloud.check_consistent();
  if (cloud.size() < min_points) {
    throw Error(std::string(who) + ": need at least " + std::to_string(min_points) +
                " points, got " + std::to_string(cloud.size()));
  }
  double z_min = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite()) {
      throw Error(std::string(who) + ": point " + std::to_string(i) +
                  " has a NaN or infinite coordinate");
    }
    z_min = std::min(z_min, cloud.points[i].z());
  }
  if (!std::isfinite(z_plane_m) || !(z_plane_m > z_min)) {
    throw Error(std::string(who) + ": the placement plane z = " + std::to_string(z_plane_m) +
                " m is not below the fruit (its top is at z = " + std::to_string(z_min) + " m)");
  }
  return z_min;
}

}  // namespace fruitmesh::detail
