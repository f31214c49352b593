#pragma once
/// \file
/// Putting a fruit on the table: its volume and centroid, a lying pose (the rule docs/rig.md
/// explains), and the transform that sets it down with its lowest point touching z = 0.

#include "fruitmesh/core/mesh.hpp"
#include "fruitmesh/core/types.hpp"

namespace fruitmesh::rig {

/// Volume, centroid and long axis of a closed mesh.
struct MassProperties {
  double volume_m3 = 0;            ///< signed_volume_m3 (compensated sum), positive outward
  Vec3 centroid = Vec3::Zero();    ///< centroid of the solid (uniform density), model frame
  Vec3 long_axis = Vec3::UnitZ();  ///< unit first principal axis of the surface (area weighted)
};

/// Error unless the mesh is closed with a positive volume.
MassProperties mass_properties(const Mesh& mesh);

/// The lying pose: among orientations whose long axis is within `max_tilt_deg` of horizontal,
/// the one with the lowest centroid above its lowest point (the stable rest of a fruit on its
/// side; a short, round fruit is not allowed to stand on its end, as the paper's strawberries lie).
struct LyingPoseParams {
  double max_tilt_deg = 30.0;  ///< largest tilt of the long axis from horizontal, degrees: a
                               ///< cone-shaped strawberry rests on its side with the axis
                               ///< tipped toward the tip by up to about this much
  int tilt_steps = 13;         ///< candidate tilts from -max to +max (5 degree steps)
  int roll_steps = 72;         ///< candidate turns about the long axis (5 degree steps)
  bool settle = false;         ///< roll the lowest candidate downhill to its exact rest (a local
                               ///< minimum of the centroid height, core/rest.hpp) instead of
                               ///< keeping the grid's pose, up to 2.5 degrees from it
};

struct LyingPose {
  Mat3 R_world_model = Mat3::Identity();  ///< rotation only; the long axis along world x, tilted
  double centroid_height_m = 0;           ///< centroid above the lowest point in this pose
  double tilt_deg = 0;                    ///< the chosen tilt of the long axis
};

/// Error for bad parameters or a mesh mass_properties refuses.
LyingPose lying_pose(const Mesh& mesh, const LyingPoseParams& params = {});

/// T_world_model that turns the model by R_world_model, then by `yaw_rad` about world z, and
/// moves it so the solid's centroid is above (x_m, y_m) and the lowest vertex is at z = 0.
Mat4 place_on_table(const Mesh& mesh, const Vec3& centroid, const Mat3& R_world_model,
                    double yaw_rad, double x_m, double y_m);

}  // namespace fruitmesh::rig
