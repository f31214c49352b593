#pragma once
/// \file
/// Plane-constrained binary-division mirror completion (paper 000, Sec. IV-B, eq. 9, Fig. 3),
/// and a horizontal-mirror baseline. Both work in the fruit frame (fruitmesh/frame), where the
/// placement plane is z = z_plane > 0 and the camera-visible top has the smallest z.

#include <cstddef>
#include <vector>

#include "fruitmesh/core/point_cloud.hpp"
#include "fruitmesh/core/types.hpp"
#include "fruitmesh/frame/fruit_frame.hpp"

namespace fruitmesh {

/// How the silhouette rim of a standing fruit is found (fit_rim_plane).
struct RimParams {
  int sectors = 36;                  ///< angular sectors about the centroid: 10 degrees each,
                                     ///< a few silhouette pixels per sector at 0.45 m
  double band_fraction = 0.25;       ///< the profile above the rim is fitted over this
                                     ///< fraction of the visible height: the near-rim
                                     ///< region where the meridian is still one circle
  std::size_t min_band_points = 30;  ///< fewer points in the band: no widest-ring estimate
  double max_meridian_radius = 3.0;  ///< a fitted meridian circle wider than this many rim
                                     ///< radii counts as straight: no widest-ring estimate
                                     ///< (a sphere's is 1; a cone's is infinite)
};

struct MirrorParams {
  double tolerance_m = 1e-4;      ///< [m] stop when the mirrored cloud's deepest point (largest
                                  ///< z) is this close to the plane: 0.1 mm, an order below the
                                  ///< sensor noise
  int max_iterations = 50;        ///< bisection cap; the bracket (a few cm) halves each step, so
                                  ///< 30 steps reach 1e-11 m and 50 only matters when it fails
  double contact_quantile = 1.0;  ///< which mirrored z must meet the plane: 1 = the largest,
                                  ///< as the paper says; below 1 (e.g. 0.99) that quantile,
                                  ///< so that one noisy top point cannot set the plane
  bool standing_rule = true;      ///< when the silhouette rim lies below the paper's plane, the
                                  ///< fruit stands on a base: mirror about the rim instead
                                  ///< (see rim_mirror_complete); false keeps the paper's plane
  RimParams rim;                  ///< the rim the standing rule compares with
};

/// How the widest ring of a fruit with nothing under it is found
/// (silhouette_mirror_complete).
struct SilhouetteParams {
  int sectors = 36;                   ///< angular sectors about the viewing axis, as RimParams
  double band_fraction = 0.5;         ///< each sector's meridian is fitted over the points
                                      ///< in this fraction of the visible depth nearest the rim
                                      ///< (the half of the arc that bends toward the widest ring)
  std::size_t min_sector_points = 6;  ///< fewer band points: no profile in that sector
                                      ///< (three fix one; twice that averages noise)
};

/// Which plane a completion mirrored about.
enum class MirrorPlane {
  kPaper,       ///< eq. 9's plane-constrained plane through P1
  kRim,         ///< the plane of the silhouette rim (standing fruit)
  kSilhouette,  ///< the widest ring along the viewing ray (no table)
};

struct MirrorResult {
  PointCloud completed;               ///< fruit frame: the input points, then their mirror images
                                      ///< (normals reflected, colours repeated, when present)
  std::size_t original_points = 0;    ///< the first original_points of `completed` are the input
  Vec3 plane_point = Vec3::Zero();    ///< a point of the symmetry plane (P1: the min-y point)
  Vec3 plane_normal = Vec3::UnitZ();  ///< its unit normal (fruit frame)
  double z_middle_m = 0.0;            ///< z of P2 and P3 at y_max for the final plane (eq. 9);
                                      ///< for the rim plane, its z at the centroid
  int iterations = 0;                 ///< bisection steps (0 for the horizontal baseline)
  double gap_m = 0.0;                 ///< contact z of the mirrored points (their max z for
                                      ///< contact_quantile 1) minus z_plane: > 0 when they pass
                                      ///< through the plane, < 0 when short of it
  bool converged = false;             ///< |gap_m| < tolerance_m
  MirrorPlane plane = MirrorPlane::kPaper;  ///< which plane was used
  std::size_t clamped_points = 0;  ///< mirror images moved up onto the placement plane (rim)
};

/// The silhouette rim of a fruit-frame cloud seen from above: in each angular sector about the
/// centroid (the frame's origin), the point farthest from the vertical axis; and the
/// least-squares plane z = a + b x + c y through those points.
struct RimPlane {
  std::vector<Vec3> rim;  ///< one point per non-empty sector
  double a = 0, b = 0, c = 0;
  double rms_m = 0;          ///< RMS of the rim points' z residuals
  double widest_drop_m = 0;  ///< how far below the rim plane the profile is widest (>= 0)
  double z_at(double x, double y) const { return a + b * x + c * y; }
  /// z of the widest ring's plane at the centroid (x = y = 0; fruit-frame z points down).
  double widest_z_at_origin() const { return a + widest_drop_m; }
};

/// Throws Error for fewer than 3 occupied sectors, sectors < 3, a band fraction outside
/// (0, 1] or a meridian radius ratio <= 0. widest_drop_m extrapolates the profile just above the
/// rim down to where it stops widening (a circular meridian fitted over the band), capped at the
/// band's height; 0 when the band has too few points or the profile does not narrow upward along a
/// curve.
RimPlane fit_rim_plane(const PointCloud& fruit_cloud, const RimParams& params = {});

/// Completion of a fruit standing on a base (a strawberry on its calyx): the visible cloud is
/// widest at its lowest visible ring, below which the body narrows only to its base, so the
/// hidden band between the rim and the table mirrors the band above the rim. Reflects every
/// point about the rim plane and moves mirror images below the placement plane up onto it
/// (the fruit cannot pass through the table). The plane is the rim plane lowered to the widest
/// ring (RimPlane::widest_drop_m). iterations = 0, converged = true.
/// Throws as mirror_complete does, and as fit_rim_plane.
MirrorResult rim_mirror_complete(const PointCloud& fruit_cloud, double z_plane_m,
                                 const RimParams& params = {});

/// Depth of the widest ring of a cloud seen along +z (fruit frame with no table: origin at the
/// centroid, z along the viewing ray away from the camera). Each sector's meridian, the points
/// (rho, z) with rho the distance from the z axis, is fitted over the band nearest the rim by
/// rho^2 = c0 + c1 z + c2 z^2: an ellipse with axes along rho and z, whose widest point is at
/// z0 = -c1 / (2 c2). That is exact for a sphere and for an ellipsoid with an axis along the
/// view, and near the widest ring it is the osculating conic of any smooth profile. The
/// sectors share z0, chosen to minimise their summed residual, which is returned held between
/// two bounds: never shallower than the median rim (each sector's outermost point; the widest
/// ring lies at or behind what is seen), never deeper than a round cross-section would put the
/// long axis (the top plus the rim's half-width across the long axis over sin 70 degrees, the
/// most a depth camera's grazing loss narrows the rim; a sphere and an ellipsoid whose depth
/// semi-axis is at most its smaller semi-axis across the view stay within it). Throws
/// Error when fewer than 3 sectors give a profile that narrows both ways, or for invalid
/// parameters.
double silhouette_widest_z(const PointCloud& fruit_cloud, const SilhouetteParams& params = {});

/// Completion of a fruit with nothing under it (hanging on its plant, or a crop with the table
/// removed): the hidden half mirrors the visible one about the plane z = silhouette_widest_z,
/// perpendicular to the viewing ray. plane = kSilhouette, iterations 0, converged true.
MirrorResult silhouette_mirror_complete(const PointCloud& fruit_cloud,
                                        const SilhouetteParams& params = {});

/// The paper's completion of a fruit-frame cloud resting on the plane z = z_plane_m. The
/// symmetry plane passes through P1 (the point of minimum y), P2 = (x_min, y_max, z_mid) and
/// P3 = (x_max, y_max, z_mid): it always contains the x direction and pivots about the
/// x-parallel line through P1. z_mid is bisected in [z_min, z_plane] (eq. 9) until the
/// mirrored cloud's maximum z (its contact_quantile) meets the plane: too deep moves the upper
/// bound down, too shallow the lower bound up. Without convergence the last plane's completion
/// is returned with converged = false.
/// With params.standing_rule, when the rim plane (fit_rim_plane) at the centroid lies below
/// the final plane at the centroid, the fruit stands rather than lies (a lying fruit's rim is
/// at or above its symmetry plane, as grazing views drop the points just above the equator),
/// and rim_mirror_complete's result is returned instead (plane = kRim). Throws Error for fewer than
/// 3 points, NaN or infinite coordinates, a cloud without y extent, a plane not below the fruit's
/// top (z_plane_m <= z_min), or invalid parameters.
MirrorResult mirror_complete(const PointCloud& fruit_cloud, double z_plane_m,
                             const MirrorParams& params = {});

/// mirror_complete(frame.cloud, frame.z_plane_m, params); map the result to the camera with
/// transform_cloud(result.completed, frame.T_camera_fruit).
MirrorResult mirror_complete(const FruitFrame& frame, const MirrorParams& params = {});

/// Baseline: mirror about the horizontal plane z = (z_min + z_plane) / 2, the one horizontal
/// plane that brings the top point (z_min) onto the placement plane; exact for any shape
/// symmetric about a horizontal plane (a sphere, an ellipsoid on its side) seen down to that
/// plane. iterations = 0, converged = true. Same errors as mirror_complete except y extent.
MirrorResult horizontal_mirror_complete(const PointCloud& fruit_cloud, double z_plane_m);

}  // namespace fruitmesh
