#include "fruitmesh/segment/outliers.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/kdtree.hpp"

namespace fruitmesh {

OutlierResult remove_statistical_outliers(const PointCloud& cloud, const OutlierParams& params) {
  const std::size_t n = cloud.size(), k = params.k;
  if (k == 0) throw Error("outlier removal: k must be at least 1");
  if (n <= k) {
    throw Error("outlier removal: needs more than k = " + std::to_string(k) + " points, got " +
                std::to_string(n));
  }
  return remove_statistical_outliers(knn_lists(cloud.points, k), params);
}

OutlierResult remove_statistical_outliers(const NeighborLists& lists, const OutlierParams& params) {
  const std::size_t n = lists.size(), k = params.k;
  if (k == 0) throw Error("outlier removal: k must be at least 1");
  if (!(params.alpha >= 0.0)) throw Error("outlier removal: alpha must be non-negative");

  // d_i of eq. 3 for every point, and the sums over all d_ij for eqs. 1 and 2.
  std::vector<double> mean_distance(n);
  double sum = 0.0, sum_sq = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t begin = lists.row_begin(i);
    if (lists.row_end(i) - begin < k) {
      throw Error("outlier removal: point " + std::to_string(i) +
                  " has fewer than k = " + std::to_string(k) + " neighbours");
    }
    double point_sum = 0.0;
    for (std::size_t j = begin; j < begin + k; ++j) {
      const double d2 = lists.squared_distances_m2[j];
      point_sum += std::sqrt(d2);
      sum_sq += d2;
    }
    sum += point_sum;
    mean_distance[i] = point_sum / static_cast<double>(k);  // eq. 3
  }
  const double nk = static_cast<double>(n) * static_cast<double>(k);
  OutlierResult result;
  result.mean_m = sum / nk;  // eq. 1
  // eq. 2 as E[d^2] - mu^2, clamped: the two agree to rounding and the square root needs >= 0.
  result.sigma_m = std::sqrt(std::max(0.0, sum_sq / nk - result.mean_m * result.mean_m));
  const double lo = result.mean_m - params.alpha * result.sigma_m;
  const double hi = result.mean_m + params.alpha * result.sigma_m;
  for (std::size_t i = 0; i < n; ++i) {
    if (mean_distance[i] >= lo && mean_distance[i] <= hi) {
      result.kept.push_back(i);
    } else {
      ++result.removed;
    }
  }
  return result;
}

}  // namespace fruitmesh
