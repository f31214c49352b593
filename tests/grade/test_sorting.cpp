// The sorting flow's pieces: pixels of camera points, and the belt's velocity from two frames.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/grade/sorting.hpp"

namespace fruitmesh {
namespace {

TEST(BeltVelocity, TheDisplacementTheFruitAgreeOnWhateverTheirOrder) {
  std::mt19937 random(5);
  std::uniform_real_distribution<double> spread(-0.15, 0.15);
  std::vector<Vec3> first;
  for (int k = 0; k < 6; ++k)
    first.emplace_back(spread(random), spread(random), 0.5 + 0.1 * spread(random));
  const Vec3 velocity(0.095, -0.01, 0.002);  // m/s
  const double dt = 0.4;
  std::vector<Vec3> second;
  for (std::size_t k = 1; k < first.size(); ++k)
    second.push_back(first[k] + velocity * dt);  // one left
  second.emplace_back(-0.3, 0.2, 0.5);           // one arrived
  std::shuffle(second.begin(), second.end(), random);
  const Vec3 measured = belt_velocity(first, second, dt, 5e-3);
  EXPECT_LT((measured - velocity).norm(), 1e-12);
}

TEST(BeltVelocity, OneFruitEachIsEnoughAndNoiseAverages) {
  EXPECT_LT(
      (belt_velocity({Vec3(0, 0, 0.5)}, {Vec3(0.04, 0, 0.5)}, 0.5, 5e-3) - Vec3(0.08, 0, 0)).norm(),
      1e-12);
  // Registration noise of 0.3 mm on each centre: the mean of five pairs is within the noise.
  std::mt19937 random(9);
  std::normal_distribution<double> noise(0, 3e-4);
  std::vector<Vec3> a, b;
  for (int k = 0; k < 5; ++k) {
    a.emplace_back(0.06 * k, 0.0, 0.5);
    b.push_back(a.back() + Vec3(0.038, 0, 0) + Vec3(noise(random), noise(random), noise(random)));
  }
  EXPECT_NEAR(belt_velocity(a, b, 0.4, 5e-3).x(), 0.095, 3e-4 / 0.4);
}

TEST(BeltVelocity, RefusesWhatCannotBeMeasured) {
  EXPECT_THROW(belt_velocity({}, {Vec3::Zero()}, 0.4, 5e-3), Error);
  EXPECT_THROW(belt_velocity({Vec3::Zero()}, {Vec3::Zero()}, 0.0, 5e-3), Error);
}

TEST(RefineDisplacement, RecoversTheShiftOfNoisySurfacesFromARoughStart) {
  // Two fruit-sized spheres sampled independently in each frame (different points, 0.3 mm
  // noise), the second frame shifted by 23.75 mm along the belt: the refinement from a start
  // 0.88 mm off must land within kTolerance, an eighth of the start's error. The two frames'
  // samples are different points, which leaves an error of its own: 0.107 mm on this draw,
  // under 0.05 on the one an earlier version of the test made (its arguments drawn in GCC's
  // order).
  constexpr double kTolerance = 1.5e-4;
  std::mt19937 random(3);
  std::normal_distribution<double> noise(0, 3e-4);
  std::uniform_real_distribution<double> unit(-1, 1);
  // Each coordinate drawn in its own statement: the order of a call's arguments is the
  // compiler's, and GCC and clang draw them in opposite orders.
  const auto draw = [&](auto& distribution) {
    const double x = distribution(random), y = distribution(random), z = distribution(random);
    return Vec3(x, y, z);
  };
  const auto sample = [&](const Vec3& shift) {
    std::vector<Vec3> points;
    for (const Vec3& centre : {Vec3(0, 0, 0.5), Vec3(0.07, 0.02, 0.51)}) {
      for (int k = 0; k < 2000; ++k) {
        Vec3 d = draw(unit);
        d.z() = -std::abs(d.z());  // the camera's side
        d.normalize();
        points.push_back(centre + 0.03 * d + draw(noise) + shift);
      }
    }
    return points;
  };
  const Vec3 truth(0.02375, 0.0, 0.0);
  const std::vector<Vec3> before = sample(Vec3::Zero()), after = sample(truth);
  const Vec3 refined = refine_displacement(before, after, truth + Vec3(8e-4, -3e-4, 2e-4), 3e-3);
  EXPECT_LT((refined - truth).norm(), kTolerance);
}

TEST(ProjectToPixels, InvertsBackProjectionWithAndWithoutDistortion) {
  Intrinsics k;
  k.width = 64;
  k.height = 48;
  k.fx = 60;
  k.fy = 58;
  k.cx = 31.5;
  k.cy = 24.2;
  for (const bool distorted : {false, true}) {
    if (distorted) {
      k.distortion = Distortion::kBrownConrady;
      k.coeffs = {0.1, -0.05, 0.001, -0.002, 0.01, 0, 0, 0};
    }
    PointCloud cloud;
    std::vector<std::uint32_t> truth;
    for (int v = 0; v < k.height; v += 5) {
      for (int u = 0; u < k.width; u += 7) {
        const Eigen::Vector2d ideal =
            undistort_normalized(k, {(u - k.cx) / k.fx, (v - k.cy) / k.fy});
        const double z = 0.3 + 0.01 * u;
        cloud.points.emplace_back(ideal.x() * z, ideal.y() * z, z);
        truth.push_back(static_cast<std::uint32_t>(v * k.width + u));
      }
    }
    cloud.points.emplace_back(0, 0, -1);  // behind the camera
    cloud.points.emplace_back(10, 0, 1);  // outside the image
    std::vector<std::uint32_t> pixels = project_to_pixels(cloud, k);
    EXPECT_EQ(pixels.back(), kNoPixel);
    pixels.pop_back();
    EXPECT_EQ(pixels.back(), kNoPixel);
    pixels.pop_back();
    EXPECT_EQ(pixels, truth) << (distorted ? "distorted" : "pinhole");
  }
}

}  // namespace
}  // namespace fruitmesh
