#include "fruitmesh/core/normals.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <string>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh {

namespace {

/// The least-squares plane of a point's k nearest neighbours (paper 001, eqs. 1-2): their mean
/// and the covariance's smallest eigenvector. `planar` is false for a degenerate neighbourhood
/// (a line, one point), which has no plane.
struct LocalPlane {
  Vec3 mean = Vec3::Zero();
  Vec3 normal = Vec3::Zero();
  bool planar = false;
};

// Point i and the first k - 1 neighbours of its row (eqs. 1-2).
LocalPlane fit_local_plane(const std::vector<Vec3>& points, const NeighborLists& lists,
                           std::size_t i, std::size_t k) {
  const std::size_t begin = lists.row_begin(i);
  const std::size_t end = std::min(lists.row_end(i), begin + (k - 1));
  LocalPlane plane;
  plane.mean = points[i];
  for (std::size_t j = begin; j < end; ++j) plane.mean += points[lists.indices[j]];
  plane.mean /= static_cast<double>(end - begin + 1);
  Mat3 covariance = (points[i] - plane.mean) * (points[i] - plane.mean).transpose();  // eq. 1
  for (std::size_t j = begin; j < end; ++j) {
    const Vec3 d = points[lists.indices[j]] - plane.mean;
    covariance += d * d.transpose();
  }
  // eq. 2, ascending. The closed-form 3x3 solver (as PCL's eigen33) is ~3x faster than the
  // iterative one; a plane's smallest eigenvalue lies far below the other two, where its
  // eigenvector is well conditioned (tests compare normals against analytic surfaces).
  Eigen::SelfAdjointEigenSolver<Mat3> solver;
  solver.computeDirect(covariance);
  plane.normal = solver.eigenvectors().col(0);
  plane.planar =
      solver.eigenvalues()(1) > 1e-12 * solver.eigenvalues()(2) && plane.normal.allFinite();
  return plane;
}

void check_inputs(const KdTree& tree, std::size_t k, const char* what) {
  if (tree.size() < 3 || k < 3) {
    throw Error(std::string(what) + " needs at least 3 points and k >= 3, got " +
                std::to_string(tree.size()) + " points, k = " + std::to_string(k));
  }
}

void check_lists(const std::vector<Vec3>& points, const NeighborLists& lists, std::size_t k,
                 const char* what) {
  if (lists.size() != points.size() || k < 3) {
    throw Error(std::string(what) + " needs one neighbour row per point and k >= 3, got " +
                std::to_string(lists.size()) + " rows for " + std::to_string(points.size()) +
                " points, k = " + std::to_string(k));
  }
}

}  // namespace

std::vector<Vec3> estimate_normals(const std::vector<Vec3>& points, const NeighborLists& lists,
                                   const NormalParams& params) {
  check_lists(points, lists, params.k, "normal estimation");
  std::vector<Vec3> normals(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const LocalPlane plane = fit_local_plane(points, lists, i, params.k);
    const Vec3 to_view = params.viewpoint - points[i];
    // A neighbourhood without a plane faces the viewer instead.
    const Vec3 n = plane.planar ? plane.normal : Vec3(to_view.normalized());
    normals[i] = n.dot(to_view) < 0 ? Vec3(-n) : n;
  }
  return normals;
}

std::vector<Vec3> smooth_to_local_planes(const std::vector<Vec3>& points,
                                         const NeighborLists& lists, std::size_t k) {
  check_lists(points, lists, k, "smoothing");
  std::vector<Vec3> smoothed(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const LocalPlane plane = fit_local_plane(points, lists, i, k);
    const Vec3& p = points[i];
    smoothed[i] = plane.planar ? Vec3(p - (p - plane.mean).dot(plane.normal) * plane.normal) : p;
  }
  return smoothed;
}

std::vector<Vec3> estimate_normals(const KdTree& tree, const NormalParams& params) {
  check_inputs(tree, params.k, "normal estimation");
  return estimate_normals(tree.points(), knn_lists(tree, params.k - 1), params);
}

std::vector<Vec3> smooth_to_local_planes(const KdTree& tree, std::size_t k) {
  check_inputs(tree, k, "smoothing");
  return smooth_to_local_planes(tree.points(), knn_lists(tree, k - 1), k);
}

}  // namespace fruitmesh
