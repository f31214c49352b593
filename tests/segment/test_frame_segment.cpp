// segment_frame_objects against segment_objects on the whole back-projected frame: the same
// objects, point for point up to the plane's sample, from a cloud a fraction of the frame's.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <set>
#include <vector>

#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/segment/segment.hpp"
#include "test_support.hpp"

namespace fruitmesh {
namespace {

DepthImage two_fruit_frame() {
  const auto dir = test::source_dir() / "tests" / "data" / "frames";
  return read_depth_image(dir / "two_fruit.png", dir / "two_fruit_rs2.json");
}

std::set<std::uint32_t> object_pixels(const DepthCloud& cloud, const SegmentResult& object) {
  std::set<std::uint32_t> out;
  for (std::size_t i : object.fruit_indices) out.insert(cloud.pixels[i]);
  return out;
}

std::size_t symmetric_difference(const std::set<std::uint32_t>& a,
                                 const std::set<std::uint32_t>& b) {
  std::vector<std::uint32_t> d;
  std::set_symmetric_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(d));
  return d.size();
}

// The two paths fit the plane on different samples of the same table (a random 32,768 of the
// whole cloud, the grid of every 4th pixel), so points at the band's edge may fall either side:
// at most 1% of an object's points (none differ on the bundled frame).
constexpr double kBandEdgeShare = 0.01;

void expect_same_objects(const DepthImage& depth, const SegmentParams& params = {}) {
  const DepthCloud whole = depth_to_cloud_with_pixels(depth);
  const std::vector<SegmentResult> expected = segment_objects(whole.cloud, params);
  const FrameObjects frame = segment_frame_objects(depth, params);
  ASSERT_EQ(frame.objects.size(), expected.size());
  EXPECT_EQ(frame.frame_points, whole.cloud.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const auto a = object_pixels(whole, expected[k]),
               b = object_pixels(frame.cloud, frame.objects[k]);
    EXPECT_LE(static_cast<double>(symmetric_difference(a, b)),
              kBandEdgeShare * static_cast<double>(a.size()))
        << "object " << k;
    EXPECT_EQ(frame.objects[k].points.input, whole.cloud.size());
    // Every point of the object is one of the frame's, at its pixel.
    for (std::size_t i : frame.objects[k].fruit_indices) {
      const std::uint32_t pixel = frame.cloud.pixels[i];
      const auto at = std::lower_bound(whole.pixels.begin(), whole.pixels.end(), pixel);
      ASSERT_NE(at, whole.pixels.end());
      EXPECT_EQ(frame.cloud.cloud.points[i],
                whole.cloud.points[static_cast<std::size_t>(at - whole.pixels.begin())]);
    }
  }
}

TEST(FrameSegment, TheSameObjectsFromAFractionOfThePoints) {
  const DepthImage depth = two_fruit_frame();
  expect_same_objects(depth);
  const FrameObjects frame = segment_frame_objects(depth);
  EXPECT_TRUE(frame.table_thinned);
  // The grid is 1/16 of the frame; the objects and what lies off the band add to it.
  EXPECT_LT(frame.cloud.cloud.size(), frame.frame_points / 4);
}

TEST(FrameSegment, ADistortedLensGivesTheSameObjects) {
  // Undistorting bends the rays off the pixel grid's lines; the band test follows them.
  DepthImage depth = two_fruit_frame();
  depth.intrinsics.distortion = Distortion::kBrownConrady;
  depth.intrinsics.coeffs = {0.05, -0.01, 0.001, -0.0005, 0, 0, 0, 0};
  expect_same_objects(depth);
  EXPECT_TRUE(segment_frame_objects(depth).table_thinned);
}

TEST(FrameSegment, WithoutATableTheWholeFrameDecides) {
  // --support none: the whole cloud, the very result of segment_objects.
  SegmentParams none;
  none.support = Support::kNone;
  const DepthImage depth = two_fruit_frame();
  const FrameObjects frame = segment_frame_objects(depth, none);
  EXPECT_FALSE(frame.table_thinned);
  const std::vector<SegmentResult> expected =
      segment_objects(depth_to_cloud_with_pixels(depth).cloud, none);
  ASSERT_EQ(frame.objects.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(frame.objects[k].fruit_indices, expected[k].fruit_indices);
  }

  // A sphere hanging in front of the camera with nothing behind it: no plane on the grid, so
  // kAuto segments the whole frame, as segment_objects does.
  DepthImage hanging;
  hanging.intrinsics.width = 320;
  hanging.intrinsics.height = 240;
  hanging.intrinsics.fx = hanging.intrinsics.fy = 300;
  hanging.intrinsics.cx = 159.5;
  hanging.intrinsics.cy = 119.5;
  hanging.intrinsics.metres_per_unit = 1e-4;
  hanging.pixels.assign(320 * 240, 0);
  const Vec3 centre(0, 0, 0.4);
  constexpr double kRadius = 0.03;
  for (int v = 0; v < 240; ++v) {
    for (int u = 0; u < 320; ++u) {
      // The ray's first hit of the sphere, by the quadratic |t r - c|^2 = R^2.
      const Vec3 r((u - 159.5) / 300.0, (v - 119.5) / 300.0, 1.0);
      const double a = r.squaredNorm(), b = -2 * r.dot(centre),
                   c = centre.squaredNorm() - kRadius * kRadius, disc = b * b - 4 * a * c;
      if (disc < 0) continue;
      const double z = (-b - std::sqrt(disc)) / (2 * a);  // r.z = 1: t is the depth
      hanging.pixels[static_cast<std::size_t>(v) * 320 + u] =
          static_cast<std::uint16_t>(std::lround(z / 1e-4));
    }
  }
  const FrameObjects alone = segment_frame_objects(hanging);
  EXPECT_FALSE(alone.table_thinned);
  ASSERT_EQ(alone.objects.size(), 1u);
  EXPECT_FALSE(alone.objects[0].on_table);
  EXPECT_EQ(alone.objects[0].fruit_indices,
            segment_objects(depth_to_cloud(hanging)).front().fruit_indices);
}

}  // namespace
}  // namespace fruitmesh
