// view_coverage: a closed surface sampled all around shows two surfaces along most rays; one
// camera's view of it shows one.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "fruitmesh/segment/coverage.hpp"

namespace fruitmesh {
namespace {

/// Points on a sphere of `radius` at `centre`, uniform by area; with `camera_side_only`,
/// only those a camera at the origin sees (facing it).
std::vector<Vec3> sphere_points(const Vec3& centre, double radius, std::size_t n,
                                bool camera_side_only, double noise_m = 0.0) {
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss;
  std::vector<Vec3> out;
  while (out.size() < n) {
    const Vec3 normal = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
    const Vec3 p = centre + radius * normal;
    if (camera_side_only && normal.dot(-p) <= 0) continue;
    out.push_back(p + noise_m * Vec3(gauss(rng), gauss(rng), gauss(rng)));
  }
  return out;
}

TEST(Coverage, AllAroundShowsTwoSurfacesOneViewOne) {
  const Vec3 centre(0.02, 0.01, 0.4);
  // All around, with 0.5 mm noise: the far side behind the near one along most rays.
  const Coverage all =
      view_coverage(sphere_points(centre, 0.025, 20000, false, 0.0005), Vec3::Zero());
  EXPECT_TRUE(all.all_sides);
  EXPECT_GT(all.share, 0.6);
  // The camera's side only, with a depth camera's noise (2 mm): one surface on every ray.
  const Coverage one = view_coverage(sphere_points(centre, 0.025, 5000, true, 0.002), Vec3::Zero());
  EXPECT_FALSE(one.all_sides);
  EXPECT_LT(one.share, 0.2);
  EXPECT_GT(one.rays, 100u);
  // Seen from elsewhere, the same all-around cloud still has two surfaces.
  EXPECT_TRUE(
      view_coverage(sphere_points(centre, 0.025, 20000, false), Vec3(0.5, 0.1, 0.2)).all_sides);
}

TEST(Coverage, TooFewOrDegeneratePointsAreNotAllSides) {
  EXPECT_FALSE(view_coverage(std::vector<Vec3>{}, Vec3::Zero()).all_sides);
  EXPECT_FALSE(view_coverage(sphere_points({0, 0, 0.4}, 0.02, 50, false), Vec3::Zero()).all_sides);
  EXPECT_FALSE(view_coverage(std::vector<Vec3>(500, Vec3(0, 0, 0.4)), Vec3::Zero()).all_sides);
}

}  // namespace
}  // namespace fruitmesh
