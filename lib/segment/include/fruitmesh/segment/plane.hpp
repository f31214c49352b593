#pragma once
/// \file
/// The placement plane (paper 000, Sec. IV-A): RANSAC on 3-point samples, then a least-squares
/// refit whose inlier threshold follows the noise measured on the plane itself, so one set of
/// defaults works from 0.25 m to 0.45 m although depth noise grows about as z^2.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fruitmesh/core/point_cloud.hpp"
#include "fruitmesh/core/types.hpp"

namespace fruitmesh {

/// The plane n . p + d = 0 (paper: Ax + By + Cz + D = 0 with (A, B, C) = n, D = d).
struct Plane {
  Vec3 normal = Vec3::UnitZ();  ///< unit normal
  double d_m = 0.0;             ///< offset, metres

  /// Signed distance, metres: positive on the side the normal points to.
  double signed_distance_m(const Vec3& p) const { return normal.dot(p) + d_m; }
};

struct PlaneParams {
  double initial_threshold_m = 0.005;  ///< [m] RANSAC inlier band before any noise is measured:
                                       ///< above 2.5 sigma of SR300 depth noise at 0.45 m
                                       ///< (~2 mm), far below a fruit's height (> 15 mm)
  double threshold_floor_m = 0.001;    ///< [m] lowest band: keeps enough inliers on
                                       ///< near-noiseless or quantised depth
  double k_sigma = 3.0;                ///< band = k_sigma * sigma: keeps 99.7% of Gaussian
                                       ///< plane points, and its truncation biases the MAD
                                       ///< estimate of sigma by < 0.5%
  int max_refinements = 20;            ///< cap on refit / re-estimate passes, far above the
                                       ///< few a table takes (docs/results.md)
  double threshold_rel_tol = 0.01;     ///< stop when the band changes by less than this
                                       ///< fraction (1%, below the estimate's sampling error)
  int ransac_max_iterations = 1000;    ///< cap on 3-point hypotheses
  double ransac_confidence = 0.999;    ///< stop sampling once an all-inlier sample has been
                                       ///< drawn with this probability (given the best count)
  double min_inlier_fraction = 0.2;    ///< a plane must hold this share of the points: the
                                       ///< table fills most of a view of one fruit
  std::size_t min_inliers = 50;        ///< and at least this many, enough for a stable sigma
  double max_noise_to_extent = 0.2;    ///< a plane's sigma is at most this share of its
                                       ///< inliers' smaller in-plane RMS spread: between the
                                       ///< noisiest tables measured and the flattest fruit
                                       ///< caps (docs/pipeline.md, section 1)
  std::uint64_t seed = 1;              ///< RANSAC sampling seed (results are reproducible)
};

struct PlaneResult {
  Plane plane;                       ///< oriented toward the camera: d > 0 (origin on + side)
  std::vector<std::size_t> inliers;  ///< indices of points with |distance| <= threshold_m
  double sigma_m = 0.0;              ///< robust residual noise: 1.4826 * MAD of inlier residuals
  double threshold_m = 0.0;          ///< final band: max(threshold_floor_m, k_sigma * sigma_m)
  int refinements = 0;               ///< refit passes run
  int ransac_iterations = 0;         ///< hypotheses drawn
  bool converged = false;            ///< band stable within threshold_rel_tol before the cap
};

/// Fits the dominant plane of a cloud in the camera frame (the camera at the origin).
/// Throws Error for fewer than 3 points, NaN or infinite coordinates, collinear or coincident
/// points, or when no plane holds max(min_inliers, min_inlier_fraction * N) points, or when
/// the best one is curved (sigma above max_noise_to_extent times its in-plane spread).
PlaneResult fit_plane(const PointCloud& cloud, const PlaneParams& params = {});

}  // namespace fruitmesh
