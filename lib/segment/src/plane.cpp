#include "fruitmesh/segment/plane.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>
#include <utility>

#include "fruitmesh/core/error.hpp"
#include "stats.hpp"

namespace fruitmesh {
namespace {

// Points whose second-largest spread is below this fraction of the largest are collinear (or
// coincident): no plane is defined, whatever RANSAC would return.
constexpr double kCollinearSpreadRatio = 1e-6;

// A 3-point sample whose cross product is this small relative to its edge lengths spans an
// angle below ~1e-9 rad: its plane is numerically meaningless, so the sample is skipped.
constexpr double kDegenerateSampleSine = 1e-9;

std::string mm(double metres) { return std::to_string(metres * 1e3) + " mm"; }

void check_params(const PlaneParams& p) {
  if (!(p.initial_threshold_m > 0) || !(p.threshold_floor_m > 0) || !(p.k_sigma > 0) ||
      !(p.threshold_rel_tol > 0) || p.max_refinements < 1 || p.ransac_max_iterations < 1 ||
      !(p.ransac_confidence > 0 && p.ransac_confidence < 1) ||
      !(p.min_inlier_fraction >= 0 && p.min_inlier_fraction <= 1) || !(p.max_noise_to_extent > 0)) {
    throw Error(
        "plane fit: invalid parameters (thresholds, k_sigma, tolerances and caps must be "
        "positive, confidence and inlier fraction in (0, 1))");
  }
}

// Sample of fast_median's pivots (512 to 640 values), and how many sample ranks either side
// of the middle they lie: the median's rank in such a sample has a standard deviation of
// 11-13, so +-40 (over 3 sd) brackets it nearly always; when it does not, the full
// selection runs instead.
constexpr std::size_t kMedianSample = 512;
constexpr std::size_t kMedianMargin = 40;

// median(values) of stats.hpp (the same order statistics, so the same value) without a full
// selection: a pass around two pivots from a sample keeps the values between them, ~16% of
// the data, and only those are selected. `values` are finite; `scratch` is reused storage.
double fast_median(const std::vector<double>& values, std::vector<double>& scratch) {
  const std::size_t n = values.size();
  const std::size_t mid = n / 2, lowest_rank = n % 2 == 1 ? mid : mid - 1;
  if (n >= 4 * kMedianSample) {
    scratch.clear();
    for (std::size_t i = 0; i < n; i += n / kMedianSample) scratch.push_back(values[i]);
    // The two pivots are order statistics of the sample: two selections, not a sort.
    const auto lo_at =
        scratch.begin() + static_cast<std::ptrdiff_t>(scratch.size() / 2 - kMedianMargin);
    const auto hi_at =
        scratch.begin() + static_cast<std::ptrdiff_t>(scratch.size() / 2 + kMedianMargin);
    std::nth_element(scratch.begin(), lo_at, scratch.end());
    const double lo = *lo_at;
    std::nth_element(lo_at + 1, hi_at, scratch.end());
    const double hi = *hi_at;
    // Branch-free: which side of a pivot a value falls is a coin toss for the predictor.
    std::size_t below = 0, kept = 0;
    scratch.resize(n);
    for (double v : values) {
      below += v < lo;
      scratch[kept] = v;
      kept += (v >= lo) & (v <= hi);
    }
    scratch.resize(kept);
    // The ranks the median needs lie among the kept values: select there.
    if (below <= lowest_rank && mid < below + scratch.size()) {
      const auto upper = scratch.begin() + static_cast<std::ptrdiff_t>(mid - below);
      std::nth_element(scratch.begin(), upper, scratch.end());
      if (n % 2 == 1) return *upper;
      return 0.5 * (*std::max_element(scratch.begin(), upper) + *upper);
    }
  }
  scratch.assign(values.begin(), values.end());
  return median(scratch);
}

// Least-squares plane of the selected points: through their centroid, normal along the
// covariance's smallest eigenvector.
Plane least_squares_plane(const std::vector<Vec3>& points, const std::vector<std::size_t>& sel) {
  const Covariance cov = covariance(points, sel);
  Eigen::SelfAdjointEigenSolver<Mat3> eig(cov.matrix);
  Plane plane;
  plane.normal = eig.eigenvectors().col(0).normalized();
  plane.d_m = -plane.normal.dot(cov.mean);
  return plane;
}

// The indices of the points within the band, into `inliers` (its storage is reused: the
// refit passes run on clouds of tens of thousands of points).
void within(const std::vector<Vec3>& points, const Plane& plane, double threshold_m,
            std::vector<std::size_t>& inliers) {
  inliers.clear();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (std::abs(plane.signed_distance_m(points[i])) <= threshold_m) inliers.push_back(i);
  }
}

std::size_t count_within(const std::vector<Vec3>& points, const Plane& plane, double threshold_m) {
  std::size_t count = 0;
  for (const Vec3& p : points) count += std::abs(plane.signed_distance_m(p)) <= threshold_m;
  return count;
}

// Sigma of the residuals from their median absolute deviation: outliers that slipped into the
// band barely move it, unlike the standard deviation. `r` and `scratch` are reused storage.
double robust_sigma(const std::vector<Vec3>& points, const std::vector<std::size_t>& sel,
                    const Plane& plane, std::vector<double>& r, std::vector<double>& scratch) {
  r.clear();
  for (std::size_t i : sel) r.push_back(plane.signed_distance_m(points[i]));
  const double centre = fast_median(r, scratch);
  for (double& v : r) v = std::abs(v - centre);
  return kMadToSigma * fast_median(r, scratch);
}

// Larger clouds (a whole camera frame) are fitted on this many points at a regular stride,
// and only the final band is applied to every point: 32,768 points give the inlier fraction
// to +-0.3% (binomial sd) and the plane's normal to a small fraction of its noise over the
// table's extent, far finer than rival planes differ. Clouds up to twice this size are fitted
// whole, so crops keep their exact fit.
constexpr std::size_t kFitSample = 32768;

std::vector<Vec3> fit_sample(const std::vector<Vec3>& points) {
  const std::size_t stride = points.size() / kFitSample;
  std::vector<Vec3> sample;
  sample.reserve(kFitSample + 1);
  for (std::size_t i = 0; i < points.size(); i += stride) sample.push_back(points[i]);
  return sample;
}

struct Hypothesis {
  Plane plane;
  std::size_t inliers = 0;
  int iterations = 0;
};

// RANSAC (paper 000, Sec. IV-A): 3-point samples, keep the plane with most inliers, stop when
// an all-inlier sample has been drawn with the requested confidence or at the cap.
Hypothesis ransac(const std::vector<Vec3>& points, const PlaneParams& params) {
  std::mt19937_64 rng(params.seed);
  std::uniform_int_distribution<std::size_t> pick(0, points.size() - 1);
  Hypothesis best;
  double needed = params.ransac_max_iterations;
  while (best.iterations < params.ransac_max_iterations && best.iterations < needed) {
    ++best.iterations;
    const std::size_t a = pick(rng), b = pick(rng), c = pick(rng);
    if (a == b || b == c || a == c) continue;
    const Vec3 u = points[b] - points[a], v = points[c] - points[a];
    const Vec3 n = u.cross(v);
    if (n.norm() <= kDegenerateSampleSine * u.norm() * v.norm()) continue;
    Plane candidate{n.normalized(), 0.0};
    candidate.d_m = -candidate.normal.dot(points[a]);
    const std::size_t count = count_within(points, candidate, params.initial_threshold_m);
    if (count <= best.inliers) continue;
    best.plane = candidate;
    best.inliers = count;
    const double w = static_cast<double>(count) / static_cast<double>(points.size());
    const double all_inlier_sample = w * w * w;
    if (all_inlier_sample >= 1.0) {
      needed = 0;
    } else if (all_inlier_sample > 0.0) {
      needed = std::log(1.0 - params.ransac_confidence) / std::log1p(-all_inlier_sample);
    }
  }
  return best;
}

PlaneResult fit_points(const std::vector<Vec3>& points, const PlaneParams& params) {
  const std::size_t n = points.size();
  // One index buffer of capacity n serves every pass below, first holding all the points.
  std::vector<std::size_t> inliers(n);
  std::iota(inliers.begin(), inliers.end(), std::size_t{0});
  std::vector<double> residuals, scratch;
  residuals.reserve(n);
  scratch.reserve(n);
  {
    const Covariance all = covariance(points, inliers);
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(all.matrix);
    const Vec3 lambda = eig.eigenvalues().cwiseMax(0.0);  // ascending
    if (lambda[2] <= 0.0 || std::sqrt(lambda[1] / lambda[2]) < kCollinearSpreadRatio) {
      throw Error("plane fit: the " + std::to_string(n) +
                  " points are collinear or coincident, no plane is defined");
    }
  }

  const std::size_t needed = std::max<std::size_t>(
      params.min_inliers,
      static_cast<std::size_t>(std::ceil(params.min_inlier_fraction * static_cast<double>(n))));
  const Hypothesis start = ransac(points, params);
  if (start.inliers < 3) throw Error("plane fit: no 3 points span a plane");

  PlaneResult result;
  result.ransac_iterations = start.iterations;
  Plane plane = start.plane;
  double threshold = params.initial_threshold_m;
  double sigma = 0.0;
  // Noise-adaptive refit: the band follows the residual spread measured on the plane itself.
  for (int pass = 1; pass <= params.max_refinements; ++pass) {
    result.refinements = pass;
    within(points, plane, threshold, inliers);
    if (inliers.size() < std::max<std::size_t>(needed, 3)) break;
    plane = least_squares_plane(points, inliers);
    sigma = robust_sigma(points, inliers, plane, residuals, scratch);
    const double next = std::max(params.threshold_floor_m, params.k_sigma * sigma);
    const bool stable = std::abs(next - threshold) <= params.threshold_rel_tol * threshold;
    threshold = next;
    if (stable) {
      result.converged = true;
      break;
    }
  }
  within(points, plane, threshold, inliers);
  result.inliers = std::move(inliers);
  if (result.inliers.size() < needed) {
    throw Error("plane fit: no plane found, the best holds " +
                std::to_string(result.inliers.size()) + " of " + std::to_string(n) +
                " points (need " + std::to_string(needed) + ")");
  }
  // Flatness: the noise across the plane against the inliers' smaller in-plane RMS spread.
  const Covariance spread = covariance(points, result.inliers);
  const double extent =
      std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Mat3>(spread.matrix).eigenvalues()[1]));
  if (!(sigma <= params.max_noise_to_extent * extent)) {
    throw Error("plane fit: no plane found, the best is curved (residual sigma " + mm(sigma) +
                " over an in-plane spread of " + mm(extent) + ")");
  }
  if (plane.d_m < 0.0) {  // orient toward the camera at the origin
    plane.normal = -plane.normal;
    plane.d_m = -plane.d_m;
  }
  result.plane = plane;
  result.sigma_m = sigma;
  result.threshold_m = threshold;
  return result;
}

}  // namespace

PlaneResult fit_plane(const PointCloud& cloud, const PlaneParams& params) {
  check_params(params);
  const std::vector<Vec3>& points = cloud.points;
  const std::size_t n = points.size();
  if (n < 3) throw Error("plane fit: need at least 3 points, got " + std::to_string(n));
  for (std::size_t i = 0; i < n; ++i) {
    if (!points[i].allFinite()) {
      throw Error("plane fit: point " + std::to_string(i) + " has a NaN or infinite coordinate");
    }
  }
  if (n <= 2 * kFitSample) return fit_points(points, params);
  PlaneResult result = fit_points(fit_sample(points), params);
  within(points, result.plane, result.threshold_m, result.inliers);
  return result;
}

}  // namespace fruitmesh
