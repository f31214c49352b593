#pragma once
/// \file
/// Fruit poses in a pile (paper 001, Sec. 2 and 4): the table plane removed, the rest clustered
/// (Euclidean), and in each cluster fruit found one at a time against a template mesh (pose
/// hypotheses from point-pair voting or FPFH matches, verified and refined by ICP), each
/// fruit's points removed before the next is sought, so touching fruit in one cluster are
/// found too; a joint refinement; the spin about each fruit's long axis resolved among its rests
/// on the table (or its turns, off it) by the points, the free space and the table, its rivals
/// reported; then the pick order. Every length parameter is derived from
/// the template's size (template.hpp), so no number is tuned to one fruit. docs/registration.md has
/// the method and the measurements behind the defaults.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "fruitmesh/core/kdtree.hpp"
#include "fruitmesh/core/mesh.hpp"
#include "fruitmesh/core/point_cloud.hpp"
#include "fruitmesh/register/features.hpp"
#include "fruitmesh/register/registration.hpp"
#include "fruitmesh/register/template.hpp"
#include "fruitmesh/segment/outliers.hpp"
#include "fruitmesh/segment/plane.hpp"

namespace fruitmesh {

/// Where pose hypotheses come from (each is then verified by ICP and the points it explains).
enum class DetectMethod {
  kPointPairVoting,  ///< PpfModel::vote: measured best on pear piles (docs/registration.md)
  kFpfhRansac,       ///< FPFH mutual matches, coarse_register with CoarseMethod::kRansac
  kFpfhMaxClique,    ///< FPFH mutual matches, coarse_register with CoarseMethod::kMaxClique
};

struct DetectParams {
  DetectMethod method = DetectMethod::kPointPairVoting;  ///< hypothesis source
  std::size_t count = 0;             ///< objects wanted; 0 = as many as are found
  PlaneParams plane;                 ///< table plane (segment module)
  std::size_t plane_points = 10000;  ///< the plane is fitted to a stride sample of about this
                                     ///< many points: the table fills most of the view, and
                                     ///< its fit is as good from a fifth of a VGA frame
  double margin_sigma = 3.0;      ///< points within max(margin_sigma * plane sigma, margin_floor_m)
                                  ///< of the plane are table (as segment_fruit cuts)
  double margin_floor_m = 0.002;  ///< [m] see margin_sigma
  OutlierParams outliers;         ///< statistical outlier removal above the table
  bool remove_outliers = false;   ///< run it: off, as it cost time and found no more fruit
                                  ///< (docs/registration.md); ICP trims flying pixels
  double cluster_factor = 1.5;    ///< cluster link distance in feature voxels: joins a
                                  ///< fruit's own points across noise, not separate fruits
  double explain_factor = 1.5;    ///< a scene point is explained by a posed template within
                                  ///< this many feature voxels (about 2 noise sigmas at
                                  ///< 0.6 m plus the voxel's own size)
  double min_fraction_auto = 0.25;   ///< with count 0, a detection must explain this share of
                                     ///< the points a fully visible template would give
  double min_fraction_count = 0.08;  ///< with a count, the floor for a candidate (the count
                                     ///< then keeps the best)
  CoarseParams coarse;  ///< FPFH methods: distances replaced by template-derived ones, method
                        ///< set from `method`
  IcpParams icp;        ///< method and trim_sigma of every ICP here; its distances (from the
                        ///< feature voxel; stop below a thousandth of it, far below the noise)
                        ///< and iteration counts are set by detect_objects
  double max_free_space_violation = 0.15;  ///< a hypothesis is dropped when more of its
                                           ///< camera-facing side than this lies in front of
                                           ///< the observed surface (seen through)
  std::size_t max_icp_points = 400;        ///< ICP runs on a stride sample of at most this many
                                           ///< points: a pose's error falls as 1/sqrt(n), far below
                                           ///< the noise long before this
  double free_space_factor = 1.5;       ///< "in front of the observed surface" means by more than
                                        ///< this many feature voxels (the explain distance)
  double table_factor = 1.5;            ///< "inside the table" means below it by more than this
                                        ///< many feature voxels
  double max_table_penetration = 0.02;  ///< and when more of its surface than this lies
                                        ///< inside the table: fruit rests on the table
  double score_factor = 0.5;   ///< the refined candidates compete on the points within this
                               ///< many feature voxels: ~2 sigma of the voxel-averaged noise,
                               ///< so a pose straddling two fruit gains nothing
  int refine_iterations = 10;  ///< ICP steps for each refined candidate, from a verified
                               ///< pose; 15 and 30 found no more pears and cost more
  int polish_iterations = 5;   ///< final ICP steps of the winner on the dense samples
  int joint_passes = 1;        ///< joint refinements after the search (each point to the object
                               ///< explaining it best, each object refitted to its own points).
                               ///< A second pass gains little for its time
                               ///< (docs/registration.md, "Earlier data sets")
  std::size_t refine_candidates = 3;     ///< verified hypotheses given a full ICP
  int verify_iterations = 6;             ///< ICP steps spent on each coarse hypothesis before the
                                         ///< best is refined
  double height_tie_factor = 0.25;       ///< pick order: heights within this share of the
                                         ///< template's smallest principal extent count as one
                                         ///< layer, ordered by visibility
  double voxel_factor = 0.5;             ///< scene voxel for everything after the plane, in feature
                                         ///< voxels: thins 1 mm pixels where noise exceeds them
  int spin_steps = 12;                   ///< spins about the long axis tried per object (30 deg
                                         ///< apart: each refines within its basin)
  double residual_inflation = 3.2;       ///< the spin cost's chi-square over this squared is the
                                         ///< evidence (neighbouring voxels' residuals correlate);
                                         ///< calibrated in docs/registration.md, "Spin"
  double min_alternative_weight = 0.01;  ///< rival spins with at least this posterior weight
                                         ///< are reported as alternatives
  double support_factor = 0.5;           ///< a pose whose lowest point is within this many feature
                                         ///< voxels of the table rests on it
  /// Threads the found objects' spins are resolved on (each reads the scene and the template
  /// only, so the result is the same on any number): 0 = TBB's default, every core, shared
  /// with a caller's own TBB work; 1 = this thread alone.
  int threads = 0;
};

/// A rival pose of a detected object the data cannot rule out.
struct PoseAlternative {
  Mat4 T_camera_model = Mat4::Identity();
  double weight = 0.0;  ///< posterior weight among the object's spin family, in (0, 1)
};

/// One object found.
struct DetectedObject {
  Mat4 T_camera_model = Mat4::Identity();       ///< template-file coordinates to camera
  Vec3 centre_camera = Vec3::Zero();            ///< the template's centroid, posed, camera frame
  Vec3 surface_centroid_camera = Vec3::Zero();  ///< centroid of its explained scene points
                                                ///< (paper 001's (v, u, q))
  double fitness = 0.0;  ///< share of the object's scene points paired in the final ICP
  double rmse_m = 0.0;   ///< final ICP RMSE (along the normals)
  int icp_iterations = 0;
  bool converged = false;
  std::size_t points = 0;         ///< scene points explained (scene voxels)
  double visible_fraction = 0.0;  ///< explained voxels over those the camera-facing side of
                                  ///< the posed template occupies, in [0, 1]
  double height_m = 0.0;          ///< centre above the table plane
  double axis_sigma_deg = 0.0;    ///< standard deviation of the spin about the long axis,
                                  ///< from the spin cost's curvature (docs/registration.md)
  double spin_weight = 1.0;       ///< the pose's posterior weight among its spin family
  std::vector<PoseAlternative> alternatives;  ///< rival spins, heaviest first
  double clearance_m = 0.0;                   ///< lowest posed surface point above the table plane
  bool on_table = false;                      ///< the clearance is within the support distance
  double axis_constraint = 0.0;    ///< sum J_i^2 about the long axis over the mean about the
                                   ///< other two axes: ~1 well constrained, ~0 free spin
  std::size_t cluster = 0;         ///< the cluster it was found in
  std::size_t template_index = 0;  ///< detect_mixed: the template it is an instance of
  int pick_order = 0;              ///< 1 = pick first
};

struct DetectResult {
  std::vector<DetectedObject> objects;  ///< in pick order
  PlaneResult plane;
  std::size_t input_points = 0;
  std::size_t above_plane = 0;  ///< voxels above the table margin, outliers removed
  std::size_t clusters = 0;
  std::size_t unexplained = 0;  ///< voxels above the table no object explains
  std::vector<std::pair<std::string, double>> timings_ms;  ///< stage, milliseconds
};

/// Finds the template's instances in a camera-frame scene (camera at the origin) on a table.
/// Objects are ordered for picking: highest above the table first; heights within the tie
/// band (height_tie_factor) count as one layer, in which the most visible (least occluded)
/// comes first. Throws Error for an empty scene or when no table plane is found.
DetectResult detect_objects(const PoseTemplate& model, const PointCloud& scene,
                            const DetectParams& params = {});

/// Several templates at once (a mixed pile): every template's instances are sought in the whole
/// scene, and the claims, in the order of the templates, are kept unless one kept already holds
/// the same fruit: more than half the points of the one explaining fewer are also the other's,
/// both counted within the smaller of their two explain distances. Then the two are scored on
/// that common ground (the above-table points within it of each posed surface, less the
/// camera-facing samples the camera saw through, each worth as many points as each of the
/// others gathered) and the higher stays: a template too small explains fewer of the fruit's
/// points, one too large shows surface where the camera saw the table. Objects carry
/// template_index and are put in pick order together; with a count, the count explaining most
/// points are kept. plane, above_plane and clusters are the first template's run's,
/// unexplained the fewest any run left, timings summed. Error for no template (or a null one)
/// and as detect_objects.
DetectResult detect_mixed(const std::vector<const PoseTemplate*>& models, const PointCloud& scene,
                          const DetectParams& params = {});

/// Rotation angles (beta, psi, omega) in degrees about x, y, z (paper 001's v, u, q) with
/// R = Rz(omega) Ry(psi) Rx(beta): fixed-axis x, then y, then z (roll-pitch-yaw). beta and
/// omega in (-180, 180], psi in [-90, 90].
Vec3 euler_xyz_deg(const Mat3& R);

}  // namespace fruitmesh
