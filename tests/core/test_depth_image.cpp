// Depth images: PNG + intrinsics written and read back, back-projection against the pinhole
// model by hand, both depth_scale conventions, and refusal of wrong images.

#include <gtest/gtest.h>

#include <string>

#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/core/error.hpp"
#include "test_support.hpp"

namespace fruitmesh {
namespace {

DepthImage sample_depth() {
  DepthImage depth;
  depth.intrinsics = test::pinhole(4, 3, 600.0, 610.0, 1.5, 1.0, 0.001);
  depth.pixels = {0,    250, 251, 65535,  //
                  1000, 0,   0,   0,      //
                  300,  400, 450, 1};
  return depth;
}

TEST(DepthImage, PngAndIntrinsicsRoundTripExactly) {
  test::TempDir dir;
  const DepthImage depth = sample_depth();
  write_depth_image(dir / "d.png", dir / "d.json", depth);
  const DepthImage back = read_depth_image(dir / "d.png", dir / "d.json");
  EXPECT_EQ(back.pixels, depth.pixels);
  EXPECT_EQ(back.intrinsics.width, 4);
  EXPECT_EQ(back.intrinsics.height, 3);
  EXPECT_EQ(back.intrinsics.fx, 600.0);
  EXPECT_EQ(back.intrinsics.cy, 1.0);
  EXPECT_DOUBLE_EQ(back.intrinsics.metres_per_unit, 0.001);
}

TEST(DepthImage, BackProjectsEveryNonZeroPixelThroughThePinholeModel) {
  const DepthImage depth = sample_depth();
  const PointCloud cloud = depth_to_cloud(depth);
  ASSERT_EQ(cloud.size(), 8u);  // 12 pixels, 4 of them zero
  // Pixel (u, v) = (3, 0) with value 65535 (the largest depth a 16-bit image holds).
  const double z = 65.535;
  EXPECT_DOUBLE_EQ(cloud.points[2].z(), z);
  EXPECT_DOUBLE_EQ(cloud.points[2].x(), (3 - 1.5) * z / 600.0);
  EXPECT_DOUBLE_EQ(cloud.points[2].y(), (0 - 1.0) * z / 610.0);
  // Pixel (0, 1) with 1000 mm lies on the row of the principal point: y = 0.
  EXPECT_DOUBLE_EQ(cloud.points[3].y(), 0.0);
}

TEST(Intrinsics, ReadsOpen3dAndRealSenseDepthScales) {
  const Intrinsics open3d =
      parse_intrinsics(R"({"fx": 1, "fy": 1, "cx": 0, "cy": 0, "depth_scale": 1000})", "o3d.json");
  const Intrinsics realsense = parse_intrinsics(
      R"({"fx": 1, "fy": 1, "cx": 0, "cy": 0, "depth_scale": 0.000125})", "rs.json");
  EXPECT_DOUBLE_EQ(open3d.metres_per_unit, 0.001);
  EXPECT_DOUBLE_EQ(realsense.metres_per_unit, 0.000125);
}

TEST(DepthImage, RefusesImagesThatAreNotSixteenBitGrey) {
  test::TempDir dir;
  const DepthImage depth = sample_depth();
  write_depth_image(dir / "d.png", dir / "d.json", depth);
  std::string png = test::read_text(dir / "d.png");
  EXPECT_THROW(decode_depth_png(png.substr(0, png.size() / 2), depth.intrinsics, "half.png"),
               Error);
  png[30] ^= 0x55;  // inside IHDR or IDAT: the CRC no longer matches
  EXPECT_THROW(decode_depth_png(png, depth.intrinsics, "flipped.png"), Error);
  Intrinsics wrong_size = depth.intrinsics;
  wrong_size.width = 640;
  EXPECT_THROW(read_depth_image(dir / "d.png",
                                (test::write_text(dir / "w.json", format_intrinsics(wrong_size)),
                                 dir / "w.json")),
               Error);
}

}  // namespace
}  // namespace fruitmesh
