// The fitted solid of revolution against analytic truth: the visible upper half of a lying
// sphere and triaxial ellipsoid (axis level, sections circles or ellipses), core's strawberry
// profile lying on its side (axis tilted, found from the normals), the contact with the table,
// a closed outward mesh, and bad input.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <utility>

#include "fruitmesh/complete/revolution.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_topology.hpp"

namespace fruitmesh {
namespace {

constexpr double kPi = std::numbers::pi;

/// What a camera straight above sees of a solid: the top surface z_top(x, y) on a grid of
/// `spacing_m`, shifted so the centroid is the origin (fruit frame, z down toward the table);
/// `z_plane` receives the table's z after the shift.
template <typename Top>
PointCloud top_view(double half_x, double half_y, double spacing_m, double table_z, Top top,
                    double& z_plane) {
  PointCloud cloud;
  for (double x = -half_x; x <= half_x; x += spacing_m) {
    for (double y = -half_y; y <= half_y; y += spacing_m) {
      if (const auto z = top(x, y)) cloud.points.emplace_back(x, y, *z);
    }
  }
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : cloud.points) mean += p;
  mean /= static_cast<double>(cloud.size());
  for (Vec3& p : cloud.points) p -= mean;
  z_plane = table_z - mean.z();
  return cloud;
}

/// The upper half of an ellipsoid with semi-axes (a, b, c) resting on the table z = c.
PointCloud ellipsoid_top(const Vec3& semi, double& z_plane) {
  return top_view(
      semi.x(), semi.y(), 0.0005, semi.z(),
      [&](double x, double y) -> std::optional<double> {
        const double s = 1.0 - std::pow(x / semi.x(), 2) - std::pow(y / semi.y(), 2);
        if (s <= 0) return std::nullopt;
        return -semi.z() * std::sqrt(s);
      },
      z_plane);
}

// What the fit loses on exact data: the 64-gon's area (0.16%), the sampled profile's ends
// (the outermost grid points lie up to 0.5 mm inside the solid's) and the interpolation
// between bin centres: measured 0.4-0.7% short on the sphere and the spheroid, so 1.5% holds
// them and would not hold a cone where a rounded end is (about 5% off).
constexpr double kExactRelTol = 0.015;
// The aspect comes from the contact of the lowest section with the table: 0.5% on exact data.
constexpr double kAspectTol = 0.005;

TEST(Revolution, LyingSphereFromAbove) {
  double z_plane = 0;
  const double r = 0.02;
  const PointCloud cloud = ellipsoid_top(Vec3(r, r, r), z_plane);
  const RevolutionFit fit = fit_revolution(cloud, z_plane);
  EXPECT_NEAR(fit.volume_m3, 4.0 / 3.0 * kPi * r * r * r,
              kExactRelTol * 4.0 / 3.0 * kPi * r * r * r);
  EXPECT_NEAR(fit.aspect, 1.0, kAspectTol);
  EXPECT_TRUE(fit.contact);
  // The axis lies level through the centre, one radius above the table (0.1 mm).
  EXPECT_NEAR(fit.axis_point.z() +
                  (0.0 - fit.axis_point.y()) * fit.axis_direction.z() / fit.axis_direction.y(),
              z_plane - r, 1e-4);
  const MeshTopology t = analyze_topology(fit.mesh);
  EXPECT_TRUE(t.closed && t.manifold && t.oriented);
  EXPECT_NEAR(signed_volume_m3(fit.mesh), fit.volume_m3, 1e-15);
}

TEST(Revolution, LyingSpheroidWithEllipticSections) {
  // Long axis along y, sections 15 mm wide and 12 mm high: aspect 0.8.
  double z_plane = 0;
  const Vec3 semi(0.015, 0.025, 0.012);
  const PointCloud cloud = ellipsoid_top(semi, z_plane);  // sets z_plane: before the call
  const RevolutionFit fit = fit_revolution(cloud, z_plane);
  const double truth = 4.0 / 3.0 * kPi * semi.prod();
  EXPECT_NEAR(fit.volume_m3, truth, kExactRelTol * truth);
  // A triaxial ellipsoid is a solid of elliptic sections about each of its level axes: along
  // y (aspect c/a = 0.8) and along x (c/b = 0.48); either fit is exact.
  const double along_y = std::abs(fit.axis_direction.y());
  EXPECT_TRUE(along_y > 0.9999 || std::abs(fit.axis_direction.x()) > 0.9999);
  EXPECT_NEAR(fit.aspect, along_y > 0.9999 ? 0.8 : 0.48, kAspectTol);
}

TEST(Revolution, StrawberryLyingOnItsSideHasATiltedAxis) {
  // core's strawberry profile r^2 = (27/4) R^2 t^2 (1 - t) (a pointed tip at t = 0, a rounded
  // shoulder at t = 1; 40 mm long, 15 mm wide) lying on its side: the lowest line of its
  // flank touches the table, which tilts the axis. A camera straight above sees the top of
  // every column: a z-buffer of the surface on a 0.5 mm grid.
  constexpr double kLength = 0.04, kRadius = 0.015, kCell = 0.0005;
  const auto radius_at = [&](double t) {
    return std::sqrt(27.0 / 4.0 * kRadius * kRadius * t * t * (1 - t));
  };
  // The tilt that lets the body rest: the axis pitched so that the lowest point of every
  // section lies at one height, found by scanning pitches for the flattest bottom line.
  const auto lowest_at = [&](double pitch, double t) {
    return -kLength * t * std::sin(pitch) + radius_at(t) * std::cos(pitch);
  };
  double pitch = 0, best_lowest = 1e9;
  for (int i = 0; i <= 600; ++i) {
    const double candidate = 0.6 * i / 600.0;
    double lowest = -1e9;
    for (int k = 0; k <= 400; ++k) lowest = std::max(lowest, lowest_at(candidate, k / 400.0));
    // The resting pitch puts the centroid lowest: the lowest point of the body's bottom line
    // relative to its mid-point is what a heavy body minimises; approximated by the pitch
    // whose bottom line is highest at its lowest point (the support line's two contacts).
    if (lowest < best_lowest) {
      best_lowest = lowest;
      pitch = candidate;
    }
  }
  const Vec3 axis(0, std::cos(pitch), -std::sin(pitch));
  const Vec3 down(0, std::sin(pitch), std::cos(pitch));
  std::map<std::pair<long, long>, double> top;
  for (int i = 0; i <= 2000; ++i) {
    const double t = i / 2000.0;
    const double r = radius_at(t);
    for (int k = 0; k < 2048; ++k) {
      const double phi = 2 * kPi * k / 2048;
      const Vec3 q =
          kLength * t * axis + r * (std::cos(phi) * Vec3::UnitX() + std::sin(phi) * down);
      const std::pair<long, long> cell{std::lround(q.x() / kCell), std::lround(q.y() / kCell)};
      const auto [it, fresh] = top.emplace(cell, q.z());
      if (!fresh) it->second = std::min(it->second, q.z());
    }
  }
  PointCloud cloud;
  for (const auto& [cell, z] : top)
    cloud.points.emplace_back(static_cast<double>(cell.first) * kCell,
                              static_cast<double>(cell.second) * kCell, z);
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : cloud.points) mean += p;
  mean /= static_cast<double>(cloud.size());
  for (Vec3& p : cloud.points) p -= mean;
  const double z_plane = best_lowest - mean.z();
  const RevolutionFit fit = fit_revolution(cloud, z_plane);
  const double truth = 9.0 / 16.0 * kPi * kRadius * kRadius * kLength;
  // Measured 3.8 degrees off the resting axis and +4.9% on this exact view: the pointed tip,
  // where r^2 grows as t^2 and the bins' straight lines in r^2 bend least well, pulls the axis
  // (docs/pipeline.md, section 6c). The bounds, 5 degrees and 6%, hold that and still tell the
  // tilted axis from a level one (a level axis misses the body's 11-degree pitch).
  constexpr double kAxisTolRad = 5.0 * kPi / 180.0, kPointedRelTol = 0.06;
  const double angle = std::acos(std::min(1.0, std::abs(fit.axis_direction.dot(axis))));
  EXPECT_GT(pitch, 2 * kAxisTolRad);  // the test's premise: a tilt a level axis would miss
  EXPECT_LT(angle, kAxisTolRad);
  EXPECT_NEAR(fit.volume_m3, truth, kPointedRelTol * truth);
}

TEST(Revolution, RefusesBadInput) {
  double z_plane = 0;
  const PointCloud cloud = ellipsoid_top(Vec3(0.02, 0.02, 0.02), z_plane);
  EXPECT_THROW(fit_revolution(PointCloud{}, z_plane), Error);
  EXPECT_THROW(fit_revolution(cloud, -1.0), Error);  // the table above the fruit
  EXPECT_THROW(fit_revolution(cloud, z_plane, Vec3::Zero()), Error);
  RevolutionParams bad;
  bad.min_aspect = 2.0;
  bad.max_aspect = 1.0;
  EXPECT_THROW(fit_revolution(cloud, z_plane, Vec3::UnitZ(), bad), Error);
  PointCloud nan = cloud;
  nan.points[5].x() = std::nan("");
  EXPECT_THROW(fit_revolution(nan, z_plane), Error);
  // Every point at one place: no extent along any axis.
  PointCloud point;
  point.points.assign(64, Vec3(0, 0, -0.01));
  EXPECT_THROW(fit_revolution(point, 0.01), Error);
}

}  // namespace
}  // namespace fruitmesh
