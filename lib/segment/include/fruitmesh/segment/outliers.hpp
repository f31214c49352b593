#pragma once
/// \file
/// Statistical outlier removal exactly as paper 000 writes it (Sec. IV-A, eqs. 1-3).

#include <cstddef>
#include <vector>

#include "fruitmesh/core/kdtree.hpp"
#include "fruitmesh/core/point_cloud.hpp"

namespace fruitmesh {

struct OutlierParams {
  std::size_t k = 20;  ///< neighbours per point (the paper gives none; 20 spans ~2 pixel rings
                       ///< of a depth image, local enough to see isolated points)
  double alpha = 3.0;  ///< band mu +- alpha * sigma: the paper's example, 3 sigma. It removes
                       ///< every isolated point 1-3 cm off a fruit (4 sigma keeps some), at
                       ///< the price of the silhouette ring on noise-free scans
                       ///< (docs/pipeline.md, section 3)
};

struct OutlierResult {
  std::vector<std::size_t> kept;  ///< indices of the points kept, increasing
  std::size_t removed = 0;        ///< points removed
  double mean_m = 0.0;            ///< mu of eq. 1: mean of all n*k neighbour distances
  double sigma_m = 0.0;           ///< sigma of eq. 2: their standard deviation
};

/// For each point, the mean distance d_i to its k nearest other points (eq. 3); mu and sigma of
/// all n*k distances d_ij (eqs. 1, 2, not of the per-point means as Open3D does); removes
/// points with d_i > mu + alpha*sigma or d_i < mu - alpha*sigma (two-sided, as the paper says).
/// Throws Error if the cloud has no more than k points or k is 0.
OutlierResult remove_statistical_outliers(const PointCloud& cloud,
                                          const OutlierParams& params = {});

/// The same over precomputed neighbourhoods (core's knn_lists): d_i from the first k entries of
/// row i. Throws Error if k is 0 or a row has fewer than k entries.
OutlierResult remove_statistical_outliers(const NeighborLists& lists,
                                          const OutlierParams& params = {});

}  // namespace fruitmesh
