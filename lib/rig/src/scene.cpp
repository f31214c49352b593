#include "fruitmesh/rig/scene.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/core/rest.hpp"
#include "fruitmesh/rig/camera.hpp"

namespace fruitmesh::rig {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

/// Any unit vector orthogonal to `a`.
Vec3 orthogonal_to(const Vec3& a) {
  const Vec3 helper = std::abs(a.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return a.cross(helper).normalized();
}

}  // namespace

MassProperties mass_properties(const Mesh& mesh) {
  const MeshTopology topology = analyze_topology(mesh);
  if (!topology.closed) {
    throw Error("rig: the mesh is not closed (" + std::to_string(topology.boundary_edges) +
                " boundary edges): a fruit needs a closed mesh for its true volume");
  }
  MassProperties out;
  out.volume_m3 = signed_volume_m3(mesh);
  if (!(out.volume_m3 > 0.0)) {
    throw Error("rig: the mesh encloses no positive volume (inward-facing or degenerate)");
  }
  const std::optional<Vec3> centroid = solid_centroid(mesh);
  if (!centroid) throw Error("rig: the mesh's tetrahedra enclose no positive volume");
  out.centroid = *centroid;
  const Vec3& o = mesh.vertices[mesh.faces.front()[0]];
  Vec3 area_mean = Vec3::Zero();
  double area_sum = 0.0;
  for_each_face_about(mesh, o, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    const double area = 0.5 * (b - a).cross(c - a).norm();
    area_sum += area;
    area_mean += area * (a + b + c) / 3.0;
  });
  if (!(area_sum > 0.0)) throw Error("rig: the mesh has no surface area");
  area_mean /= area_sum;
  // Long axis: first principal axis of the surface, each triangle weighing its area (vertex
  // counts would favour densely meshed regions).
  Mat3 covariance = Mat3::Zero();
  for_each_face_about(mesh, o, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    const double area = 0.5 * (b - a).cross(c - a).norm();
    for (const Vec3& p : {a, b, c}) {
      const Vec3 d = p - area_mean;
      covariance += (area / 3.0) * d * d.transpose();
    }
  });
  const Eigen::SelfAdjointEigenSolver<Mat3> eigen(covariance);
  out.long_axis = eigen.eigenvectors().col(2).normalized();
  return out;
}

LyingPose lying_pose(const Mesh& mesh, const LyingPoseParams& params) {
  if (!(params.max_tilt_deg >= 0.0 && params.max_tilt_deg < 90.0) || params.tilt_steps < 1 ||
      params.roll_steps < 1) {
    throw Error("rig: lying pose needs 0 <= max tilt < 90 degrees and at least one step");
  }
  const MassProperties mass = mass_properties(mesh);
  const Vec3 axis = mass.long_axis;
  const Vec3 e1 = orthogonal_to(axis), e2 = axis.cross(e1);
  double best_height = std::numeric_limits<double>::infinity();
  Vec3 best_down = e1;
  double best_tilt = 0.0;
  for (int i = 0; i < params.tilt_steps; ++i) {
    const double tilt_deg =
        params.tilt_steps == 1
            ? 0.0
            : -params.max_tilt_deg + 2.0 * params.max_tilt_deg * i / (params.tilt_steps - 1);
    for (int j = 0; j < params.roll_steps; ++j) {
      const double roll = 2.0 * std::numbers::pi * j / params.roll_steps;
      const double tilt = tilt_deg * kDegToRad;
      // "Down" in model coordinates; the support function h(d) = max (v - c) . d is how high
      // the centroid stands when the fruit rests on the plane below it along d.
      const Vec3 down =
          std::cos(tilt) * (std::cos(roll) * e1 + std::sin(roll) * e2) + std::sin(tilt) * axis;
      double height = -std::numeric_limits<double>::infinity();
      for (const Vec3& v : mesh.vertices) height = std::max(height, (v - mass.centroid).dot(down));
      // Strictly lower only: among ties (a symmetric fruit) the first candidate, so the pose
      // does not flicker between equivalent ones with rounding.
      if (height < best_height - 1e-12) {
        best_height = height;
        best_down = down;
        best_tilt = tilt_deg;
      }
    }
  }
  if (params.settle) {
    best_down = roll_to_rest(mesh.vertices, mass.centroid, best_down);
    best_height = rest_height(mesh.vertices, mass.centroid, best_down);
    best_tilt = std::asin(std::clamp(axis.dot(best_down), -1.0, 1.0)) / kDegToRad;
  }
  // World axes in model coordinates: z up = -down, x = the long axis made horizontal.
  const Vec3 up = -best_down;
  const Vec3 x = (axis - axis.dot(up) * up).normalized();
  const Vec3 y = up.cross(x);
  Mat3 R_model_world;
  R_model_world.col(0) = x;
  R_model_world.col(1) = y;
  R_model_world.col(2) = up;
  LyingPose pose;
  pose.R_world_model = R_model_world.transpose();
  pose.centroid_height_m = best_height;
  pose.tilt_deg = best_tilt;
  return pose;
}

Mat4 place_on_table(const Mesh& mesh, const Vec3& centroid, const Mat3& R_world_model,
                    double yaw_rad, double x_m, double y_m) {
  if (mesh.vertices.empty()) throw Error("rig: cannot place an empty mesh");
  const Mat3 R = Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()).toRotationMatrix() * R_world_model;
  double lowest = std::numeric_limits<double>::infinity();
  for (const Vec3& v : mesh.vertices) lowest = std::min(lowest, (R * (v - centroid)).z());
  Mat4 T = Mat4::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = Vec3(x_m, y_m, -lowest) - R * centroid;
  return T;
}

}  // namespace fruitmesh::rig
