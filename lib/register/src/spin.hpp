#pragma once
// The spin of a found fruit about its long axis, resolved or admitted (internal to the register
// module; docs/registration.md, "Spin").
//
// A lying pear fits its visible points almost as well spun by a large angle about its long axis,
// so the pose the search returns is only one of a family. This stage tries the whole family:
// the pose turned about the posed long axis in equal steps (re-seated on the table when the
// fruit rests on it, as a supported fruit must), each refined by ICP on the object's own points,
// and every refined pose scored by one cost with physical terms only (see spin_cost): how far
// the points lie from the surface, how much of the surface the camera saw through, how much of
// it sinks into the table. The cheapest wins; rivals whose cost is within the evidence the data
// gives are reported as alternatives with their posterior weights, and the spin's standard
// deviation comes from the cost's curvature about the winner.

#include <vector>

#include "depth_grid.hpp"
#include "fruitmesh/register/pile.hpp"

namespace fruitmesh::detail {

struct SpinContext {
  const PoseTemplate& model;
  const DepthGrid& grid;  ///< the whole scene's nearest depths
  const Plane& table;
  /// The spin's settings: spin_steps, max_icp_points (candidates are refined on a stride
  /// sample of this many), verify_iterations (ICP steps refining each candidate),
  /// polish_iterations (the winner's, on every point), residual_inflation and
  /// min_alternative_weight.
  const DetectParams& params;
  IcpParams icp;                 ///< distances as detect_objects sets them
  double support_distance = 0;   ///< [m] a pose this close to the table rests on it
  double points_per_sample = 1;  ///< scene voxels one template feature sample stands for
};

struct SpinResult {
  Mat4 T_camera_model = Mat4::Identity();
  IcpResult fit;  ///< the winner's ICP (T_target_source = T_model_camera)
  std::vector<PoseAlternative> alternatives;  ///< the rivals worth reporting, heaviest first
  double weight = 1.0;                        ///< the winner's posterior weight among the family
  double sigma_deg = 180.0;                   ///< the winner's spin standard deviation
  double clearance_m = 0.0;                   ///< lowest posed surface point above the table
  bool on_table = false;                      ///< clearance within the support distance
};

/// Two poses (T_camera_model) put the template's centroid within `distance` of each other and
/// turn it by less than 10 degrees relative to each other: one pose.
bool same_pose(const PoseTemplate& model, const Mat4& a, const Mat4& b, double distance);

/// The best spin of the object posed by T_camera_model whose scene points (camera frame) are
/// `points`, its rivals and its spin uncertainty.
SpinResult resolve_spin(const Mat4& T_camera_model, const std::vector<Vec3>& points,
                        const SpinContext& ctx);

}  // namespace fruitmesh::detail
