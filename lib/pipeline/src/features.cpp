#include "fruitmesh/pipeline/features.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh {
namespace {

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

/// Area of the convex hull of 2-D points (Andrew's monotone chain, then the shoelace sum).
double convex_hull_area(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() < b.y();
  });
  if (p.size() < 3) return 0;
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  double twice_area = 0;
  for (std::size_t i = 0; i + 1 < k; ++i) {
    twice_area += hull[i].x() * hull[i + 1].y() - hull[i + 1].x() * hull[i].y();
  }
  return 0.5 * std::abs(twice_area);
}

}  // namespace

std::vector<const char*> shape_descriptor_names() {
  return {"area_cm2",    "aabb_x_m",    "aabb_y_m",    "aabb_z_m",    "pc1_m",       "pc2_m",
          "pc3_m",       "height_bin0", "height_bin1", "height_bin2", "height_bin3", "height_bin4",
          "height_bin5", "height_bin6", "height_bin7", "depth_m"};
}

std::vector<double> shape_descriptors(const PointCloud& cloud, double z_plane_m, double depth_m) {
  if (cloud.size() < 3) throw Error("shape descriptors need at least 3 fruit points");
  std::vector<Eigen::Vector2d> projected;
  projected.reserve(cloud.size());
  Vec3 lo = cloud.points.front(), hi = lo, mean = Vec3::Zero();
  for (const Vec3& p : cloud.points) {
    projected.emplace_back(p.x(), p.y());
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    mean += p;
  }
  mean /= static_cast<double>(cloud.size());
  Mat3 covariance = Mat3::Zero();
  for (const Vec3& p : cloud.points) covariance += (p - mean) * (p - mean).transpose();
  covariance /= static_cast<double>(cloud.size());
  const Vec3 eigen = Eigen::SelfAdjointEigenSolver<Mat3>(covariance).eigenvalues();  // ascending

  std::vector<double> features;
  features.push_back(convex_hull_area(std::move(projected)) * 1e4);
  for (int k = 0; k < 3; ++k) features.push_back(hi[k] - lo[k]);
  for (int k = 2; k >= 0; --k) features.push_back(std::sqrt(std::max(eigen[k], 0.0)));
  // Heights above the plane run from 0 (the plane) to z_plane - z_min (the top).
  const double top = z_plane_m - lo.z();
  std::array<double, kHeightHistogramBins> bins{};
  for (const Vec3& p : cloud.points) {
    const double h = (z_plane_m - p.z()) / top;
    const int bin =
        std::clamp(static_cast<int>(h * kHeightHistogramBins), 0, kHeightHistogramBins - 1);
    bins[bin] += 1.0 / static_cast<double>(cloud.size());
  }
  features.insert(features.end(), bins.begin(), bins.end());
  features.push_back(depth_m);
  return features;
}

}  // namespace fruitmesh
