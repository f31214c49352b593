#pragma once
// A noise-free depth scan computed in closed form: a pinhole camera at the origin looking down
// +z at a table (the plane z = table_z) with an axis-aligned ellipsoid resting on it. Each
// pixel's ray meets the ellipsoid or the table at a point found by solving the quadratic, so
// the cloud is exact and independent of the rig module's ray caster.

#include <cmath>

#include "fruitmesh/core/point_cloud.hpp"

namespace fruitmesh::test {

struct AnalyticScene {
  double table_z_m = 0.35;                    ///< camera height above the table
  Vec3 semi_axes_m = Vec3(0.02, 0.02, 0.02);  ///< ellipsoid semi-axes (x, y, z camera frame)
  Vec3 centre_offset_m = Vec3::Zero();        ///< x, y offset of the fruit from the optical axis
  double fx = 475, fy = 475, cx = 319.5, cy = 239.5;  ///< SR300-like depth intrinsics
  int width = 640, height = 480;
  double table_half_width_m = 0.09;  ///< table points kept within this of the fruit
};

/// The cloud the camera sees: table and fruit points, camera frame, metres.
inline PointCloud analytic_scan(const AnalyticScene& s) {
  // The ellipsoid rests on the table: its lowest point (largest z) touches z = table_z.
  const Vec3 centre(s.centre_offset_m.x(), s.centre_offset_m.y(), s.table_z_m - s.semi_axes_m.z());
  PointCloud cloud;
  for (int v = 0; v < s.height; ++v) {
    for (int u = 0; u < s.width; ++u) {
      const Vec3 ray((u - s.cx) / s.fx, (v - s.cy) / s.fy, 1.0);
      // Solve |(t ray - centre) / axes|^2 = 1 for the nearest t > 0.
      const Vec3 d = ray.cwiseQuotient(s.semi_axes_m);
      const Vec3 o = (-centre).cwiseQuotient(s.semi_axes_m);
      const double a = d.squaredNorm(), b = 2 * o.dot(d), c = o.squaredNorm() - 1;
      const double discriminant = b * b - 4 * a * c;
      if (discriminant >= 0) {
        const double t = (-b - std::sqrt(discriminant)) / (2 * a);
        cloud.points.push_back(t * ray);
        continue;
      }
      const Vec3 table = s.table_z_m * ray;  // the ray meets the table at z = table_z
      if (std::abs(table.x() - centre.x()) <= s.table_half_width_m &&
          std::abs(table.y() - centre.y()) <= s.table_half_width_m) {
        cloud.points.push_back(table);
      }
    }
  }
  return cloud;
}

}  // namespace fruitmesh::test
