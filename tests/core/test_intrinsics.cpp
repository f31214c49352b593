// Intrinsics in every format users hold (tests/data/intrinsics, written by hand as each tool
// writes them), the same cloud through each, and lens distortion against analytic values and
// round trips.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/intrinsics.hpp"
#include "fruitmesh/core/png.hpp"
#include "test_support.hpp"

namespace fruitmesh {
namespace {

const std::filesystem::path kDir =
    std::filesystem::path(FRUITMESH_SOURCE_DIR) / "tests/data/intrinsics";

/// Clouds from one depth image through two readings of one camera agree to this: the issue's
/// 1e-9 m, far above double rounding of a 1 m point (2e-16 m) and of Newton's 1e-14 stop.
constexpr double kSameCloudM = 1e-9;
/// Round trips through distortion and back: Newton stops at 1e-14 in normalised units, and a
/// forward evaluation adds a few ulps.
constexpr double kRoundTrip = 1e-12;

/// A depth image of a 640x480 camera with a slanted plane in it, every 7th pixel empty.
DepthImage slanted_plane(const Intrinsics& in) {
  DepthImage depth;
  depth.intrinsics = in;
  depth.pixels.resize(640 * 480);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * 640 + u;
      depth.pixels[i] = i % 7 == 0 ? 0 : static_cast<std::uint16_t>(400 + u / 2 + v / 3);
    }
  }
  return depth;
}

double largest_difference_m(const PointCloud& a, const PointCloud& b) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    worst = std::max(worst, (a.points[i] - b.points[i]).norm());
  }
  return worst;
}

TEST(Intrinsics, EveryFormatReadsTheSameCamera) {
  const std::vector<std::pair<std::string, std::string>> files = {
      {"fruitmesh.json", "fruitmesh"},
      {"open3d.json", "open3d"},
      {"realsense.json", "realsense"},
      {"ros1_camera_info.yaml", "ros"},
      {"ros2_camera_info.yaml", "ros"},
      {"ros_camera_info.json", "ros"},
      {"ros_calibration.yaml", "ros-calibration"}};
  const Intrinsics reference = read_intrinsics(kDir / "fruitmesh.json");
  const PointCloud reference_cloud = depth_to_cloud(slanted_plane(reference));
  for (const auto& [file, format] : files) {
    SCOPED_TRACE(file);
    const Intrinsics in = read_intrinsics(kDir / file);
    EXPECT_EQ(in.format, format);
    EXPECT_EQ(in.width, 640);
    EXPECT_EQ(in.height, 480);
    EXPECT_EQ(in.fx, 615.25);
    EXPECT_EQ(in.fy, 614.5);
    EXPECT_EQ(in.cx, 321.75);
    EXPECT_EQ(in.cy, 238.5);
    EXPECT_DOUBLE_EQ(in.metres_per_unit, 0.001);
    EXPECT_FALSE(in.distorted());
    EXPECT_LE(largest_difference_m(depth_to_cloud(slanted_plane(in)), reference_cloud),
              kSameCloudM);
  }
}

TEST(Intrinsics, OneLensInEveryFormatThatCarriesDistortionGivesOneCloud) {
  const Intrinsics reference = read_intrinsics(kDir / "distorted_fruitmesh.json");
  ASSERT_TRUE(reference.distorted());
  EXPECT_EQ(reference.distortion, Distortion::kBrownConrady);
  const PointCloud reference_cloud = depth_to_cloud(slanted_plane(reference));
  // The lens moves the corner pixels' points by millimetres: the undistortion did something.
  EXPECT_GT(
      largest_difference_m(reference_cloud,
                           depth_to_cloud(slanted_plane(read_intrinsics(kDir / "fruitmesh.json")))),
      1e-3);
  for (const char* file : {"distorted_realsense.json", "distorted_ros2_camera_info.yaml",
                           "distorted_ros_calibration.yaml"}) {
    SCOPED_TRACE(file);
    const Intrinsics in = read_intrinsics(kDir / file);
    EXPECT_EQ(in.distortion, Distortion::kBrownConrady);
    EXPECT_EQ(in.coeffs, reference.coeffs);
    EXPECT_LE(largest_difference_m(depth_to_cloud(slanted_plane(in)), reference_cloud),
              kSameCloudM);
  }
}

TEST(Intrinsics, ARadialLensMovesAPointAsThePolynomialSays) {
  Intrinsics in;
  in.fx = in.fy = 600;
  in.distortion = Distortion::kBrownConrady;
  in.coeffs[0] = 0.1;                      // k1 alone: x' = x (1 + k1 r^2)
  const Eigen::Vector2d ideal(0.3, -0.4);  // r^2 = 0.25
  const Eigen::Vector2d seen = distort_normalized(in, ideal);
  EXPECT_NEAR(seen.x(), 0.3 * 1.025, 1e-15);
  EXPECT_NEAR(seen.y(), -0.4 * 1.025, 1e-15);
  // RealSense's inverse model applies the same polynomial the other way round.
  in.distortion = Distortion::kInverseBrownConrady;
  const Eigen::Vector2d undistorted = undistort_normalized(in, ideal);
  EXPECT_NEAR(undistorted.x(), 0.3 * 1.025, 1e-15);
  EXPECT_NEAR(undistorted.y(), -0.4 * 1.025, 1e-15);
}

TEST(Intrinsics, DistortionRoundTripsInBothDirectionsForEveryModel) {
  const std::array<double, 8> coeffs = {0.12, -0.25, 0.0015, -0.0008, 0.09, 0.02, -0.01, 0.005};
  for (Distortion model : {Distortion::kBrownConrady, Distortion::kModifiedBrownConrady,
                           Distortion::kInverseBrownConrady, Distortion::kRationalPolynomial}) {
    SCOPED_TRACE(distortion_name(model));
    Intrinsics in;
    in.fx = in.fy = 600;
    in.distortion = model;
    in.coeffs = coeffs;
    if (model != Distortion::kRationalPolynomial) in.coeffs[5] = in.coeffs[6] = in.coeffs[7] = 0;
    // A D435's field of view reaches |x| 0.75, |y| 0.5 in normalised units.
    for (double x = -0.75; x <= 0.75; x += 0.125) {
      for (double y = -0.5; y <= 0.5; y += 0.125) {
        const Eigen::Vector2d p(x, y);
        EXPECT_LE((undistort_normalized(in, distort_normalized(in, p)) - p).norm(), kRoundTrip);
        EXPECT_LE((distort_normalized(in, undistort_normalized(in, p)) - p).norm(), kRoundTrip);
      }
    }
  }
}

TEST(Intrinsics, RealSenseModelsByNameAndNumber) {
  const std::string base = R"({"width": 4, "height": 3, "ppx": 1, "ppy": 1, "fx": 2, "fy": 2,
                               "coeffs": [0.1, 0, 0, 0, 0], "model": )";
  EXPECT_EQ(parse_intrinsics(base + R"("Inverse Brown Conrady"})", "a").distortion,
            Distortion::kInverseBrownConrady);
  EXPECT_EQ(parse_intrinsics(base + R"("distortion.modified_brown_conrady"})", "b").distortion,
            Distortion::kModifiedBrownConrady);
  EXPECT_EQ(parse_intrinsics(base + "2}", "c").distortion, Distortion::kInverseBrownConrady);
  EXPECT_EQ(parse_intrinsics(base + "4}", "d").distortion, Distortion::kBrownConrady);
  EXPECT_THROW(parse_intrinsics(base + R"("Kannala Brandt4"})", "e"), Error);
  EXPECT_THROW(parse_intrinsics(base + "3}", "f"), Error);  // F-theta
}

TEST(Intrinsics, WrittenAndReadBackWithTheirDistortion) {
  Intrinsics in = read_intrinsics(kDir / "distorted_realsense.json");
  const Intrinsics back = parse_intrinsics(format_intrinsics(in), "back.json");
  EXPECT_EQ(back.distortion, in.distortion);
  EXPECT_EQ(back.coeffs, in.coeffs);
  EXPECT_EQ(back.fx, in.fx);
  EXPECT_DOUBLE_EQ(back.metres_per_unit, in.metres_per_unit);
}

/// Each bad file gives one Error naming it, never a guess.
TEST(Intrinsics, RefusesWhatItCannotRead) {
  const std::vector<std::string> bad = {
      "",
      "   \n",
      "[1, 2, 3]",
      R"({"fx": 1, "fy": 1, "cx": 0, "cy": 0})",                            // no depth_scale
      R"({"width": 4, "height": 3, "intrinsic_matrix": [1, 0, 0, 0, 1]})",  // 5 numbers
      R"({"width": 4, "height": 3, "intrinsic_matrix": [1, 0.5, 0, 0, 1, 0, 0, 0, 1]})",  // skew
      R"({"width": 4, "height": 3, "K": [1, 0, 0, 0, 1, 0, 0, 0, 2]})",   // last row not 0 0 1
      R"({"width": 4, "height": 3, "K": [-1, 0, 0, 0, 1, 0, 0, 0, 1]})",  // negative focal
      R"({"width": 4, "height": 3, "K": [1, 0, 0, 0, 1, 0, 0, 0, 1], "D": [0.1, 0, 0, 0],
          "distortion_model": "equidistant"})",
      R"({"width": 4, "height": 3, "ppx": 1, "ppy": 1, "fx": 2, "fy": 2, "model": "none",
          "coeffs": [0.3, 0, 0, 0, 0]})",  // coefficients without a model
      R"({"camera": 1})",
      "width: 4\nheight: 3\nK: [1, 0, 0, 0, 1, 0, 0, 0, 1\n",  // unclosed flow sequence
      "width: 4\n\theight: 3\n",                               // tab indentation
      "width: &w 4\n",                                         // anchor
      "width: 4\nwidth: 5\n",                                  // key twice
      "k: {a: 1}\n",                                           // flow mapping
      "fx: .nan\nfy: 1\ncx: 0\ncy: 0\ndepth_scale: 1000\n",    // not finite
  };
  for (const std::string& text : bad) {
    SCOPED_TRACE(text);
    try {
      parse_intrinsics(text, "cam.yaml");
      ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind("cam.yaml: ", 0), 0u) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  }
}

TEST(DepthImage, ColoursAndLabelsComeFromImagesOfTheDepthsSize) {
  test::TempDir dir;
  DepthImage depth;
  depth.intrinsics = test::pinhole(3, 2, 500, 500, 1, 0.5, 0.001);
  depth.pixels = {0, 300, 301, 302, 0, 303};
  DepthCloud cloud = depth_to_cloud_with_pixels(depth);
  EXPECT_EQ(cloud.pixels, (std::vector<std::uint32_t>{1, 2, 3, 5}));
  ColorImage colour;
  colour.width = 3;
  colour.height = 2;
  for (std::uint8_t i = 0; i < 6; ++i)
    colour.pixels.push_back({i, static_cast<std::uint8_t>(10 * i), 7});
  attach_colors(cloud, colour, 3, 2, "rgb.png");
  ASSERT_EQ(cloud.cloud.colors.size(), 4u);
  EXPECT_EQ(cloud.cloud.colors[2], (Rgb8{3, 30, 7}));
  ColorImage wrong = colour;
  wrong.width = 2;
  EXPECT_THROW(attach_colors(cloud, wrong, 3, 2, "rgb.png"), Error);
}

TEST(DepthImage, LabelImagesKeepTheirValuesAtEightAndSixteenBits) {
  test::TempDir dir;
  PngImage eight{.width = 3, .height = 1, .channels = 1, .bit_depth = 8, .bytes = {0, 7, 255}};
  test::write_text(dir / "l8.png", encode_png(eight));
  EXPECT_EQ(read_label_image(dir / "l8.png").labels, (std::vector<std::uint16_t>{0, 7, 255}));
  PngImage sixteen{
      .width = 2, .height = 1, .channels = 1, .bit_depth = 16, .bytes = {0x01, 0x02, 0, 9}};
  test::write_text(dir / "l16.png", encode_png(sixteen));
  EXPECT_EQ(read_label_image(dir / "l16.png").labels, (std::vector<std::uint16_t>{0x0102, 9}));
  PngImage rgb{.width = 1, .height = 1, .channels = 3, .bit_depth = 8, .bytes = {1, 2, 3}};
  test::write_text(dir / "rgb.png", encode_png(rgb));
  EXPECT_THROW(read_label_image(dir / "rgb.png"), Error);
  EXPECT_EQ(read_color_image(dir / "rgb.png").pixels.front(), (Rgb8{1, 2, 3}));
}

}  // namespace
}  // namespace fruitmesh
