// FPFH of one cloud by pcl::FPFHEstimation and by fruitmesh::compute_fpfh, bin by bin.
// The cloud: an ellipsoid of semi-axes 50, 35, 30 mm sampled at about 2,500 points with its
// exact normals and 0.5 mm of seeded noise on the positions (so pair features spread over
// the bins instead of sitting on bin edges). Radius 12 mm, about 5 point spacings.
#include <pcl/features/fpfh.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "fruitmesh/core/kdtree.hpp"
#include "fruitmesh/register/features.hpp"

int main() {
  constexpr double kRadius = 0.012;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.0005);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<fruitmesh::Vec3> points, normals;
  while (points.size() < 2500) {
    const fruitmesh::Vec3 d(u(rng), u(rng), u(rng));
    if (d.norm() > 1.0 || d.norm() < 1e-3) continue;
    const fruitmesh::Vec3 s = d.normalized();
    points.emplace_back(0.05 * s.x() + noise(rng), 0.035 * s.y() + noise(rng),
                        0.03 * s.z() + noise(rng));
    normals.push_back(fruitmesh::Vec3(s.x() / 0.05, s.y() / 0.035, s.z() / 0.03).normalized());
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::PointCloud<pcl::Normal>::Ptr cloud_normals(new pcl::PointCloud<pcl::Normal>);
  for (std::size_t i = 0; i < points.size(); ++i) {
    cloud->push_back(pcl::PointXYZ(static_cast<float>(points[i].x()),
                                   static_cast<float>(points[i].y()),
                                   static_cast<float>(points[i].z())));
    cloud_normals->push_back(pcl::Normal(static_cast<float>(normals[i].x()),
                                         static_cast<float>(normals[i].y()),
                                         static_cast<float>(normals[i].z())));
    // fruitmesh gets the same float-rounded values PCL sees.
    points[i] = cloud->back().getVector3fMap().cast<double>();
    normals[i] = cloud_normals->back().getNormalVector3fMap().cast<double>();
  }
  pcl::FPFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33> estimation;
  estimation.setInputCloud(cloud);
  estimation.setInputNormals(cloud_normals);
  estimation.setSearchMethod(
      pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  estimation.setRadiusSearch(kRadius);
  pcl::PointCloud<pcl::FPFHSignature33> pcl_fpfh;
  estimation.compute(pcl_fpfh);

  fruitmesh::FeatureParams params;
  params.radius_m = kRadius;
  const std::vector<fruitmesh::Fpfh> ours =
      fruitmesh::compute_fpfh(fruitmesh::KdTree(points), normals, params);

  double max_diff = 0.0, sum_diff = 0.0;
  std::size_t differing = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t b = 0; b < fruitmesh::kFpfhSize; ++b) {
      const double d = std::fabs(double(pcl_fpfh[i].histogram[b]) - double(ours[i][b]));
      max_diff = std::max(max_diff, d);
      sum_diff += d;
      if (d > 1e-2) ++differing;
    }
  }
  std::printf(
      "%zu points, radius %.0f mm: max |PCL - fruitmesh| %.3g, mean %.3g, bins off by "
      "more than 0.01: %zu of %zu\n",
      points.size(), kRadius * 1e3, max_diff,
      sum_diff / double(points.size() * fruitmesh::kFpfhSize), differing,
      points.size() * fruitmesh::kFpfhSize);
  return max_diff < 0.05 ? 0 : 1;
}
