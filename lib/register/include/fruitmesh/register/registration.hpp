#pragma once
/// \file
/// Rigid registration (paper 001, Sec. 2): the least-squares transform between matched point
/// sets (eqs. 12-19, solved by SVD), correspondences in FPFH space, coarse estimates robust to
/// wrong matches (RANSAC, greedy maximum clique) or free of descriptors (point-pair voting),
/// and ICP fine registration (point-to-point and point-to-plane, trimmed, Tukey-weighted).
/// Every transform is T_target_source: it maps source coordinates to target coordinates.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fruitmesh/core/kdtree.hpp"
#include "fruitmesh/core/types.hpp"
#include "fruitmesh/register/features.hpp"

namespace fruitmesh {

/// The rigid T minimising sum_i w_i |target_i - (R source_i + t)|^2 (eq. 15): centroids
/// (eq. 16), centred sets (eq. 17), R from the SVD of their cross-covariance with the
/// reflection case folded back (Kabsch/Umeyama, eq. 18), t = o - R o' (eq. 19). `weights` is
/// empty (all 1) or one non-negative weight per pair. Throws Error for mismatched sizes, fewer
/// than 3 pairs or a zero total weight. Collinear sets leave the rotation about their line
/// undetermined; the one returned is then the SVD's.
Mat4 fit_rigid_transform(const std::vector<Vec3>& source, const std::vector<Vec3>& target,
                         const std::vector<double>& weights = {});

/// A source-target index pair.
struct Correspondence {
  std::size_t source = 0;
  std::size_t target = 0;
};

/// Pairs (i, j) where target descriptor j is the nearest of source descriptor i and i the
/// nearest of j (Euclidean distance in the 33-D FPFH space, exact kd-tree search, nanoflann),
/// ordered by source index. Empty when either side is empty.
std::vector<Correspondence> mutual_matches(const std::vector<Fpfh>& source,
                                           const std::vector<Fpfh>& target);

enum class CoarseMethod {
  kRansac,     ///< 3-pair samples with edge-length checks, scored by pairs within a distance
  kMaxClique,  ///< the largest set of pairwise length-consistent pairs (greedy clique), fitted
};

struct CoarseParams {
  CoarseMethod method = CoarseMethod::kRansac;  ///< measured on pear piles: docs/registration.md
  double inlier_distance_m = 0.008;  ///< [m] a pair agrees with a hypothesis when its mapped
                                     ///< source lies this close to its target: ~2 feature
                                     ///< spacings, the pairs' own position scatter
  double edge_similarity = 0.9;      ///< a RANSAC sample's edges must agree in length to this
                                     ///< ratio (Open3D's CorrespondenceCheckerBasedOnEdge-
                                     ///< Length default): rigid motion keeps lengths. Clique
                                     ///< pairs must agree to inlier_distance_m instead
  double min_edge_m = 0.01;          ///< [m] sample edges shorter than this are rejected: they
                                     ///< leave the rotation ill-conditioned
  int max_iterations = 2000;         ///< RANSAC samples drawn (edge-rejected ones included);
                                     ///< for the clique, the most seeds grown
  std::size_t keep = 8;              ///< best distinct hypotheses returned, for verification
                                     ///< by the caller (smooth fruit gives near-ties)
  std::uint64_t seed = 1;            ///< RANSAC sampling seed: results are reproducible
};

/// One coarse hypothesis.
struct CoarseHypothesis {
  Mat4 T_target_source = Mat4::Identity();
  std::size_t inliers = 0;  ///< correspondences within inlier_distance_m after mapping
};

struct CoarseResult {
  std::vector<CoarseHypothesis> hypotheses;  ///< best first; at most `keep`; each refitted
                                             ///< to its inlier pairs (eq. 15)
  int iterations = 0;                        ///< samples drawn
  std::size_t correspondences = 0;           ///< pairs offered
};

/// Coarse rigid estimates from putative correspondences between the point sets. Fewer than 3
/// correspondences give no hypothesis. Throws Error if an index is out of range.
CoarseResult coarse_register(const std::vector<Vec3>& source, const std::vector<Vec3>& target,
                             const std::vector<Correspondence>& correspondences,
                             const CoarseParams& params = {});

/// Point-pair-feature voting (Drost et al., "Model globally, match locally", CVPR 2010): every
/// pair of oriented template points is hashed by (distance, three angles); every scene pair
/// looks its feature up and votes for (template reference point, rotation about its normal).
/// Descriptor-free: it needs no distinctive local shape, which the smooth fruit lacks (FPFH
/// matches on the pear piles are right about 1 time in 10: docs/registration.md).
struct PpfParams {
  double distance_step_m = 0.007;    ///< [m] distance quantum and sampling step (Drost: 5% of
                                     ///< the diameter; detect_objects its own, measured:
                                     ///< docs/registration.md)
  int angle_bins = 30;               ///< bins over 2 pi for the voted rotation; the three
                                     ///< feature angles use half as many over pi (Drost: 12 deg)
  std::size_t reference_stride = 5;  ///< every n-th scene point is a reference (Drost: 1/5)
  std::size_t keep = 10;             ///< pose clusters returned, most votes first
  double cluster_distance_m = 0.01;  ///< [m] poses that put the template's centre closer
                                     ///< than this (and turn less than cluster_angle_rad
                                     ///< apart) pool their votes
  double cluster_angle_rad = 0.4;    ///< [rad] ~23 deg, two angle bins
};

/// The template's hashed pair features, built once (O(N^2) pairs).
class PpfModel {
 public:
  /// `points` and unit outward `normals` of the template, sampled about distance_step_m apart.
  /// Throws Error if the sizes differ, there are fewer than 2 points or a step is not positive.
  PpfModel(std::vector<Vec3> points, std::vector<Vec3> normals, const PpfParams& params = {});

  /// Pose hypotheses for the scene's oriented points (normals toward the camera, i.e. outward):
  /// here T_target_source maps template coordinates to scene coordinates, and `inliers` holds
  /// the pooled votes. Throws Error if the sizes differ.
  std::vector<CoarseHypothesis> vote(const std::vector<Vec3>& points,
                                     const std::vector<Vec3>& normals) const;
  /// The same, on the scene's kd-tree (its points are the scene points), for a caller that
  /// needs the tree afterwards too.
  std::vector<CoarseHypothesis> vote(const KdTree& scene, const std::vector<Vec3>& normals) const;

  const PpfParams& params() const { return params_; }
  std::size_t pairs() const { return entries_.size(); }

 private:
  struct Entry {
    std::uint32_t point;
    float alpha_bins;  ///< the pair's angle about the reference normal, in rotation bins
  };
  std::uint32_t key(const Vec3& p1, const Vec3& n1, const Vec3& p2, const Vec3& n2,
                    bool& valid) const;

  PpfParams params_;
  std::vector<Vec3> points_, normals_;
  Vec3 centre_ = Vec3::Zero();  ///< mean of the points: where pose clusters are compared
  double max_distance_m_ = 0.0;
  std::size_t distance_bins_ = 0;
  std::vector<double> cos_edges_;       ///< cos(k pi / (angle_bins / 2)), k = 1 .. half - 1: the
                                        ///< feature angles' bin edges, binned by their cosines
  std::vector<std::uint32_t> offsets_;  ///< CSR: entries of key k at [offsets_[k], offsets_[k+1])
  std::vector<Entry> entries_;
};

enum class IcpMethod {
  kPointToPoint,  ///< SVD step (eqs. 12-19) on nearest-point pairs
  kPointToPlane,  ///< linearised step minimising distances along the target normals
};

struct IcpParams {
  IcpMethod method = IcpMethod::kPointToPlane;  ///< converges in a few iterations on smooth
                                                ///< surfaces where point-to-point slides
  int max_iterations = 30;                      ///< cap on steps
  double max_distance_m = 0.01;   ///< [m] pairs further apart are ignored: a coarse pose
                                  ///< is within about a feature spacing, and points of
                                  ///< other objects lie further
  double trim_sigma = 3.0;        ///< after each step the gate becomes trim_sigma * the RMS pair
                                  ///< distance: Gaussian noise inside, clutter out
  double min_distance_m = 0.002;  ///< [m] the gate never shrinks below this, so noise of
                                  ///< a few mm (SR300 at 0.6 m: 2.9 mm sigma) is kept
  double translation_tolerance_m = 1e-6;  ///< [m] converged when a step moves less than this
  double rotation_tolerance_rad = 1e-6;   ///< [rad] and turns less than this
  /// Zero: free rigid motion. A unit vector u (target frame): planar motion only, turns about
  /// u and shifts perpendicular to it, as an object resting on a table of normal u slides and
  /// turns on it without tipping (point-to-plane only; the table normal mapped into the target
  /// frame).
  Vec3 planar_normal = Vec3::Zero();
};

struct IcpResult {
  Mat4 T_target_source = Mat4::Identity();
  int iterations = 0;
  bool converged = false;   ///< the last step was below both tolerances before the cap
  double fitness = 0.0;     ///< share of source points paired within the final gate
  double rmse_m = 0.0;      ///< root mean square pair distance (point-to-plane: along normals)
  std::size_t inliers = 0;  ///< pairs used in the last step
  double gate_m = 0.0;      ///< the final gate
};

/// ICP of `source` onto the points of `target` from `initial`: each step pairs every mapped
/// source point with its nearest target point inside the gate, weights the pair by Tukey's
/// biweight of its distance over the gate, and solves eqs. 12-19 (point-to-point) or the
/// linearised point-to-plane problem. Point-to-plane needs one unit normal per target point. Throws
/// Error if the normals do not match, the target is empty or the parameters are out of range.
IcpResult icp(const std::vector<Vec3>& source, const KdTree& target,
              const std::vector<Vec3>& target_normals, const Mat4& initial,
              const IcpParams& params = {});

}  // namespace fruitmesh
