#pragma once
/// \file
/// Surface normals from the neighbourhood covariance (paper 001, eqs. 1-2): the eigenvector of
/// the smallest eigenvalue of the k nearest neighbours' covariance, turned toward a viewpoint.

#include <cstddef>
#include <vector>

#include "fruitmesh/core/kdtree.hpp"
#include "fruitmesh/core/point_cloud.hpp"

namespace fruitmesh {

struct NormalParams {
  std::size_t k = 12;             ///< neighbours, the point itself included: two pixel rings of a
                                  ///< depth image, enough for a stable plane fit under noise
  Vec3 viewpoint = Vec3::Zero();  ///< normals face it: the camera, at the camera-frame origin
};

/// Unit normals, one per point of `tree`, each with n . (viewpoint - p) >= 0. A point whose
/// neighbours are collinear or coincide gets the direction to the viewpoint.
/// Throws Error when the tree holds fewer than 3 points or k < 3.
std::vector<Vec3> estimate_normals(const KdTree& tree, const NormalParams& params = {});

/// Each point moved onto the least-squares plane of its k nearest neighbours (itself included).
/// Noise along the normal shrinks (1 mm to 0.53 mm for k = 20 on a 0.7 mm grid, where the
/// neighbourhood is barely wider than the noise; up to sqrt(k) on wider ones) while the surface
/// stays put to second order in the neighbourhood's size over the curvature radius. The hull
/// of noisy points grows outward with the noise, which this takes out (docs/pipeline.md).
/// Throws Error when the tree holds fewer than 3 points or k < 3.
std::vector<Vec3> smooth_to_local_planes(const KdTree& tree, std::size_t k);

/// estimate_normals over precomputed neighbourhoods: point i with the first params.k - 1 of
/// its row (fewer when the row is shorter). `lists` must have one row per point.
/// Throws Error when the sizes disagree or params.k < 3.
std::vector<Vec3> estimate_normals(const std::vector<Vec3>& points, const NeighborLists& lists,
                                   const NormalParams& params = {});

/// smooth_to_local_planes over precomputed neighbourhoods, as estimate_normals above.
std::vector<Vec3> smooth_to_local_planes(const std::vector<Vec3>& points,
                                         const NeighborLists& lists, std::size_t k);

/// The sum of the outer products d d^T of the vectors added (eq. 1's scatter before the mean
/// is taken out), kept as its six distinct entries in scalars: Eigen's d * d^T would build a
/// 3x3 temporary a point, each stored and read back.
struct ScatterSum {
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;

  void add(const Vec3& d) {
    xx += d.x() * d.x();
    xy += d.x() * d.y();
    xz += d.x() * d.z();
    yy += d.y() * d.y();
    yz += d.y() * d.z();
    zz += d.z() * d.z();
  }

  Mat3 matrix() const {
    Mat3 m;
    m << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    return m;
  }
};

/// The least-squares plane of a point and its nearest neighbours (paper 001, eqs. 1-2): their
/// mean and the covariance's smallest eigenvector. `planar` is false for a degenerate
/// neighbourhood (a line, one point), which has no plane.
struct LocalPlane {
  Vec3 mean = Vec3::Zero();
  Vec3 normal = Vec3::Zero();  ///< unit, of either sign
  bool planar = false;
};

/// The plane of point i and the first k - 1 entries of its row (fewer when the row is shorter).
/// Throws Error for k < 3, `lists` without one row per point, or i out of range.
LocalPlane fit_local_plane(const std::vector<Vec3>& points, const NeighborLists& lists,
                           std::size_t i, std::size_t k);

/// fit_local_plane for every point. Throws Error when `lists` has not one row per point or
/// k < 3.
std::vector<LocalPlane> fit_local_planes(const std::vector<Vec3>& points,
                                         const NeighborLists& lists, std::size_t k);

/// Each point moved onto its plane, or kept where the plane is degenerate: the last step of
/// smooth_to_local_planes, for planes fitted elsewhere. Throws Error unless there is one plane
/// per point.
std::vector<Vec3> project_onto_planes(const std::vector<Vec3>& points,
                                      const std::vector<LocalPlane>& planes);

/// Outward unit normals of samples of a closed surface seen from all sides, where no single
/// viewpoint orients them: each point's local-plane normal (k nearest, itself included),
/// oriented by Hoppe et al.'s propagation (SIGGRAPH 1992): along a minimum spanning tree of the
/// k-nearest graph weighted 1 - |n_i . n_j|, so orientation passes between near-parallel
/// planes first, each normal turned to agree with its parent's. A component starts from its
/// point farthest from the centroid, whose outward normal points away from it. Then the sign
/// the divergence theorem fixes: over a closed surface the integral of n . (p - c) is three
/// times the volume, positive, so a negative sum turns every normal. A degenerate
/// neighbourhood's normal is the direction from the centroid. Throws Error for fewer than k
/// points, k < 3, or a coordinate that is not finite.
std::vector<Vec3> outward_normals(const std::vector<Vec3>& points, std::size_t k);

/// The eigenvalues of a symmetric positive semi-definite 3x3 matrix (a covariance) and a unit
/// eigenvector of the smallest, the normal of a local plane fit (paper 001, eq. 2).
struct SmallestEigenpair {
  double smallest = 0;         ///< to a few ulps of the largest
  double middle = 0;           ///< these two from a quadratic: to ~1e-8 of the largest when they
  double largest = 0;          ///< nearly coincide, enough to tell a plane from a line
  Vec3 vector = Vec3::Zero();  ///< unit eigenvector of `smallest`; zero for a zero or
                               ///< non-finite matrix. When the smallest eigenvalue is not
                               ///< simple (a line, a point) it is an arbitrary unit vector:
                               ///< tell those by `middle` against `largest`
};

/// Newton's method on the characteristic polynomial from 0, which converges to the smallest
/// root from below without overshoot (the polynomial is convex there), then the eigenvector
/// as the largest cross product of two rows of A - smallest I. No trigonometry, unlike the
/// closed form for all three: a fifth of the time, with the same accuracy where a normal is
/// defined (tests compare it with Eigen's iterative solver). Only the upper triangle is read.
SmallestEigenpair smallest_eigenpair(const Mat3& a);

}  // namespace fruitmesh
