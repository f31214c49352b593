#include "fruitmesh/segment/coverage.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "fruitmesh/core/statistics.hpp"

namespace fruitmesh {

Coverage view_coverage(const std::vector<Vec3>& points, const Vec3& viewpoint,
                       const CoverageParams& params) {
  Coverage out;
  if (points.size() < 2 || params.grid < 1) return out;
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  const Vec3 axis = (centroid - viewpoint).normalized();
  if (!axis.allFinite()) return out;
  // A right-handed frame about the central ray: depth along it, the angles across.
  const Vec3 across = axis.unitOrthogonal(), up = axis.cross(across);
  std::vector<double> a, b, depth;
  a.reserve(points.size());
  b.reserve(points.size());
  depth.reserve(points.size());
  for (const Vec3& p : points) {
    const Vec3 q = p - viewpoint;
    const double t = q.dot(axis);
    if (!(t > 0) || !q.allFinite()) continue;  // behind the viewpoint: on no ray of it
    a.push_back(q.dot(across) / t);
    b.push_back(q.dot(up) / t);
    depth.push_back(q.norm());
  }
  if (depth.size() < 2) return out;
  std::vector<double> scratch = a;
  const double a0 = quantile(scratch, 0.01), a1 = quantile(scratch, 0.99);
  scratch = b;
  const double b0 = quantile(scratch, 0.01), b1 = quantile(scratch, 0.99);
  // The cloud's thickness: its extent along its smallest principal axis.
  Mat3 scatter = Mat3::Zero();
  for (const Vec3& p : points) scatter += (p - centroid) * (p - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> solver(scatter);
  const Vec3 thin = solver.eigenvectors().col(0);  // eigenvalues ascending
  scratch.clear();
  for (const Vec3& p : points) scratch.push_back((p - centroid).dot(thin));
  const double thickness = quantile(scratch, 0.99) - quantile(scratch, 0.01);
  if (!(a1 > a0) || !(b1 > b0) || !(thickness > 0)) return out;

  const int n = params.grid;
  std::vector<std::vector<double>> cells(static_cast<std::size_t>(n) * n);
  for (std::size_t i = 0; i < depth.size(); ++i) {
    // Beyond the percentiles (tested before the cast: a far point's cell number may not fit
    // an int).
    const double fu = (a[i] - a0) / (a1 - a0) * n, fv = (b[i] - b0) / (b1 - b0) * n;
    if (!(fu >= 0 && fu < n && fv >= 0 && fv < n)) continue;
    const int u = static_cast<int>(fu), v = static_cast<int>(fv);
    cells[static_cast<std::size_t>(v) * n + u].push_back(depth[i]);
  }
  const double gap = params.gap_of_thickness * thickness;
  for (std::vector<double>& cell : cells) {
    if (cell.size() < 2) continue;
    ++out.rays;
    std::sort(cell.begin(), cell.end());
    for (std::size_t k = 1; k < cell.size(); ++k) {
      if (cell[k] - cell[k - 1] > gap) {
        ++out.two_surfaces;
        break;
      }
    }
  }
  out.share = out.rays ? static_cast<double>(out.two_surfaces) / static_cast<double>(out.rays) : 0;
  out.all_sides = points.size() >= params.min_points && out.share >= params.min_share;
  return out;
}

}  // namespace fruitmesh
