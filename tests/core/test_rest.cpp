// Rests of a body on a level plane against analytic cases: a sphere, a ball whose centroid is
// off its centre, an ellipsoid.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/rest.hpp"

namespace fruitmesh {
namespace {

// Points on the ellipsoid x^2/a^2 + y^2/b^2 + z^2/c^2 = 1 along a Fibonacci lattice of
// directions: about n evenly spread points.
std::vector<Vec3> ellipsoid_points(double a, double b, double c, int n) {
  std::vector<Vec3> out;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(1.0 - z * z);
    out.emplace_back(a * r * std::cos(golden * i), b * r * std::sin(golden * i), c * z);
  }
  return out;
}

double angle_between(const Vec3& u, const Vec3& v) {
  return std::acos(std::clamp(u.normalized().dot(v.normalized()), -1.0, 1.0));
}

// 20,000 points on a body of 50 mm: neighbours about 1.25 mm apart, so the discrete support
// function lies within about (1.25 mm)^2 / (8 * 50 mm) = 4 um of the smooth one. A rest then
// sits within sqrt(2 * 4 um / h'') of the smooth rest, h'' the support function's curvature
// there: 0.1 m for the ellipsoid (0.02 rad at most), only the 10 mm centroid offset for the
// weighted ball (0.03 rad; twice that allowed).
constexpr int kPoints = 20000;
constexpr double kHeightTolerance = 1e-5;
constexpr double kAngleTolerance = 0.02;      // rad
constexpr double kBallAngleTolerance = 0.06;  // rad

TEST(Rest, SphereRestsAtItsRadiusInEveryDirection) {
  const std::vector<Vec3> sphere = ellipsoid_points(0.05, 0.05, 0.05, kPoints);
  for (const Vec3& d :
       {Vec3(0, 0, -1), Vec3(1, 2, 3).normalized(), Vec3(-1, 0.5, 0).normalized()}) {
    EXPECT_NEAR(rest_height(sphere, Vec3::Zero(), d), 0.05, kHeightTolerance);
  }
}

TEST(Rest, BallWithOffCentreCentroidRollsHeavySideDown) {
  // A 50 mm ball whose centroid lies 10 mm below its centre (a weighted ball): one rest, with
  // the centroid straight below the centre at 50 - 10 mm, reached from anywhere but the top.
  const std::vector<Vec3> ball = ellipsoid_points(0.05, 0.05, 0.05, kPoints);
  const Vec3 centroid(0, 0, -0.01);
  for (const Vec3& start : {Vec3(1, 0, -0.2), Vec3(0, 1, 0.5), Vec3(-1, -1, -1)}) {
    const Vec3 d = roll_to_rest(ball, centroid, start);
    EXPECT_LT(angle_between(d, Vec3(0, 0, -1)), kBallAngleTolerance) << start.transpose();
    EXPECT_NEAR(rest_height(ball, centroid, d), 0.04, kHeightTolerance);
  }
  const std::vector<Vec3> rests = rest_directions(ball, centroid);
  ASSERT_EQ(rests.size(), 1U);
  EXPECT_LT(angle_between(rests.front(), Vec3(0, 0, -1)), kBallAngleTolerance);
}

TEST(Rest, EllipsoidRestsOnlyOnItsShortestAxis) {
  // Semi-axes 50, 35, 25 mm: h is smallest (25 mm) along +-z, a saddle along +-y and a
  // maximum along +-x, so the two rests are +-z.
  const std::vector<Vec3> body = ellipsoid_points(0.05, 0.035, 0.025, kPoints);
  const std::vector<Vec3> rests = rest_directions(body, Vec3::Zero());
  ASSERT_EQ(rests.size(), 2U);
  for (const Vec3& d : rests) {
    EXPECT_LT(std::min(angle_between(d, Vec3::UnitZ()), angle_between(d, -Vec3::UnitZ())),
              kAngleTolerance);
    EXPECT_NEAR(rest_height(body, Vec3::Zero(), d), 0.025, kHeightTolerance);
  }
  // Started on its side (long axis tipped 60 degrees from the table), it rolls flat.
  const Vec3 start(std::cos(std::numbers::pi / 3), 0.1, -std::sin(std::numbers::pi / 3));
  EXPECT_LT(angle_between(roll_to_rest(body, Vec3::Zero(), start), -Vec3::UnitZ()),
            kAngleTolerance);
}

TEST(Rest, RefusesAnEmptyBodyAndAZeroDirection) {
  EXPECT_THROW(rest_height({}, Vec3::Zero(), Vec3::UnitZ()), Error);
  EXPECT_THROW(roll_to_rest({Vec3::UnitX()}, Vec3::Zero(), Vec3::Zero()), Error);
  EXPECT_THROW(rest_directions({Vec3::UnitX()}, Vec3::Zero(), 0), Error);
}

}  // namespace
}  // namespace fruitmesh
