#pragma once
// Small statistics shared by the segment sources (internal header).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "fruitmesh/core/normals.hpp"
#include "fruitmesh/core/statistics.hpp"
#include "fruitmesh/core/types.hpp"

namespace fruitmesh {

struct Covariance {
  Vec3 mean = Vec3::Zero();
  Mat3 matrix = Mat3::Zero();  ///< 1/n sum (p - mean)(p - mean)^T
};

/// Mean and covariance of points[sel[i]] (two passes: the mean first, then centred sums, which
/// keeps a 0.35 m offset from swamping millimetre spreads).
inline Covariance covariance(const std::vector<Vec3>& points, const std::vector<std::size_t>& sel) {
  Covariance c;
  if (sel.empty()) return c;
  for (std::size_t i : sel) c.mean += points[i];
  c.mean /= static_cast<double>(sel.size());
  ScatterSum products;
  for (std::size_t i : sel) products.add(points[i] - c.mean);
  c.matrix = products.matrix() / static_cast<double>(sel.size());
  return c;
}

/// 1 / Phi^-1(3/4): turns the median absolute deviation of Gaussian data into its sigma.
inline constexpr double kMadToSigma = 1.4826;

/// kMadToSigma times the median absolute deviation from the median; reorders `values` and
/// leaves them as the absolute deviations.
inline double robust_sigma(std::vector<double>& values) {
  const double centre = median(values);
  for (double& v : values) v = std::abs(v - centre);
  return kMadToSigma * median(values);
}

}  // namespace fruitmesh
