#pragma once
/// \file
/// Local geometry and descriptors of paper 001, Sec. 2: curvature from the neighbourhood
/// covariance (eq. 3, see surface_variation for how ours differs), the Darboux-frame pair
/// features (eqs. 4-9), PFH and FPFH (eq. 10) in PCL's bin layout, so values can be checked
/// against pcl::PFHEstimation and pcl::FPFHEstimation on the same cloud, normals and radius.

#include <array>
#include <cstddef>
#include <vector>

#include "fruitmesh/core/kdtree.hpp"
#include "fruitmesh/core/types.hpp"

namespace fruitmesh {

/// Surface variation of every point of `tree` over its k nearest neighbours (itself included):
/// lambda_min / (lambda_0 + lambda_1 + lambda_2) of the neighbourhood covariance (eq. 1), in
/// [0, 1/3]; 0 on a plane, 1/3 for isotropic scatter. Paper 001's eq. 3 puts the largest
/// eigenvalue on top, which measures how elongated the neighbourhood is (1/3 to 1) rather than
/// how far it bends out of its plane; this is the usual surface-variation curvature (Pauly et
/// al. 2002, PCL's `curvature`). Throws Error when the tree holds fewer than 3 points or k < 3.
std::vector<double> surface_variation(const KdTree& tree, std::size_t k);

/// The four pair features of eqs. 4-9 in PCL's convention (pcl::computePairFeatures): the
/// Darboux frame is put on the point whose normal makes the smaller angle with the line
/// joining the two points, which makes the tuple symmetric in the pair.
struct PairFeature {
  double theta = 0.0;       ///< eq. 9 (omega): atan2(w . n_t, u . n_t), radians in [-pi, pi]
  double alpha = 0.0;       ///< eq. 7 (beta): v . n_t, in [-1, 1]
  double phi = 0.0;         ///< eq. 8 (psi): u . (p_t - p_s) / d, in [-1, 1]
  double distance_m = 0.0;  ///< d = |p_t - p_s|, metres
};

/// The pair feature of (p1, n1) and (p2, n2) with unit normals; false (and a zero feature)
/// when the points coincide or the joining line is parallel to the source normal.
bool pair_feature(const Vec3& p1, const Vec3& n1, const Vec3& p2, const Vec3& n2, PairFeature& out);

inline constexpr std::size_t kFpfhBins = 11;             ///< per angle, PCL's default
inline constexpr std::size_t kFpfhSize = 3 * kFpfhBins;  ///< 33: theta, alpha, phi blocks
inline constexpr std::size_t kPfhSplits = 5;             ///< per feature, PCL's default
inline constexpr std::size_t kPfhSize = kPfhSplits * kPfhSplits * kPfhSplits;  ///< 125

using Fpfh = std::array<float, kFpfhSize>;  ///< each 11-bin block sums to 100 (or 0)
using Pfh = std::array<float, kPfhSize>;    ///< sums to 100 (or 0)

struct FeatureParams {
  double radius_m = 0.02;  ///< [m] neighbourhood radius rho (Sec. 2); callers derive it from
                           ///< the point spacing (about 5 spacings) and the object size
};

/// PFH of each point of `tree`: every pair of its radius neighbourhood (itself included) binned
/// into a 5x5x5 histogram of (theta, alpha, phi), index t + 5 a + 25 p, normalised to 100, as
/// pcl::PFHEstimation. `normals` are unit and one per point. O(N k^2): for small clouds.
/// Throws Error if the sizes differ or the radius is not positive.
std::vector<Pfh> compute_pfh(const KdTree& tree, const std::vector<Vec3>& normals,
                             const FeatureParams& params = {});

/// FPFH of each point of `tree` (eq. 10). The simplified histogram (SPFH) of a point bins the
/// pair features with each radius neighbour into three 11-bin blocks (theta, alpha, phi), each
/// normalised to 100; the FPFH is the sum of the neighbours' SPFHs weighted by 1 / d^2 and
/// renormalised per block to 100, as pcl::FPFHEstimation (PCL 1.13) computes it. Eq. 10 also
/// adds the point's own SPFH and writes the weight 1 / omega_i with a 1/k factor: PCL and
/// Open3D both leave the own term out (Open3D's source: it matched better) and weight by the
/// squared distance; the 1/k cancels in the renormalisation. Values match PCL's
/// (bench/pcl_fpfh). A point without neighbours gets zeros.
/// Throws Error if the sizes differ or the radius is not positive.
std::vector<Fpfh> compute_fpfh(const KdTree& tree, const std::vector<Vec3>& normals,
                               const FeatureParams& params = {});

}  // namespace fruitmesh
