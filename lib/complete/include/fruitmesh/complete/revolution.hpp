#pragma once
/// \file
/// Completion by a fitted solid of revolution (not in paper 000): the fruit as a body whose
/// sections across a straight axis are ellipses of one aspect, fitted to the visible surface and
/// resting on the table. Works in the fruit frame (fruitmesh/frame): the placement plane is
/// z = z_plane > 0, the camera-visible top has the smallest z, y runs along the fruit's length.
/// docs/pipeline.md, section 6c, gives the equations and where the model fails.

#include <cstddef>
#include <vector>

#include "fruitmesh/core/mesh.hpp"
#include "fruitmesh/core/point_cloud.hpp"
#include "fruitmesh/core/types.hpp"

namespace fruitmesh {

struct RevolutionParams {
  int bins = 16;      ///< profile samples along the axis: each holds a sixteenth of the fruit's
                      ///< length (2-3 mm on a strawberry) and some 30 fit points
  int segments = 64;  ///< mesh vertices round each section: the polygon keeps 99.84% of the
                      ///< ellipse's area, (64 / 2 pi) sin(2 pi / 64)
  std::size_t max_fit_points = 480;  ///< the axis search uses an even stride sample of this
                                     ///< many points: 30 per bin
  int max_evaluations = 400;         ///< Nelder-Mead budget for the four axis parameters
  double min_aspect = 0.25;          ///< the bracket of a section's vertical over horizontal
  double max_aspect = 4.0;           ///< semi-axis: no fruit is flatter or taller than 4:1
};

struct RevolutionFit {
  Mesh mesh;                            ///< fruit frame, closed, outward
  double volume_m3 = 0;                 ///< the mesh's (signed_volume_m3)
  Vec3 axis_point = Vec3::Zero();       ///< where the axis crosses the plane y = 0
  Vec3 axis_direction = Vec3::UnitY();  ///< unit, toward +y
  double aspect = 1;                    ///< k: vertical over horizontal semi-axis, every section
  std::vector<double> t_m;              ///< profile: positions along the axis from axis_point
  std::vector<double> radius_m;         ///< horizontal semi-axis at each t (0 at both ends)
  double residual_m = 0;                ///< mean |rho - r(t)| of the fitted points
  int evaluations = 0;                  ///< objective evaluations of the axis search
  bool contact = true;  ///< false when no aspect in the bracket lets the body touch the table
};

/// Fits the solid to a fruit-frame cloud resting on z = z_plane_m (eqs. R1-R4 of
/// docs/pipeline.md): for an axis through (x0, 0, z0) along (a, 1, b), every point's position t
/// along it and its offsets h (horizontal) and v (vertical) across it give
/// rho = sqrt(h^2 + (v / k)^2); the profile r is the median rho in each of `bins` bins of t; the
/// aspect k is the one that makes the lowest section touch the table; the axis minimises the
/// mean |rho - r| plus the mean distance by which the solid's sections reach outside the
/// silhouette seen along `view_direction` (from the camera toward the fruit, fruit frame: +z
/// for a camera straight above). Throws Error for fewer than 3 * bins points, non-finite
/// coordinates, a plane not below the fruit's top, a zero view direction, or invalid
/// parameters.
RevolutionFit fit_revolution(const PointCloud& fruit_cloud, double z_plane_m,
                             const Vec3& view_direction = Vec3::UnitZ(),
                             const RevolutionParams& params = {});

}  // namespace fruitmesh
