// The report's mesh pictures against what a sphere and an ellipsoid must look like: the
// silhouette's area, its proportions, the shading's brightest point, an open mesh's inside.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/png.hpp"
#include "fruitmesh/core/primitives.hpp"
#include "fruitmesh/report/render.hpp"

namespace fruitmesh::report {
namespace {

PngImage decoded(const std::string& png) {
  return decode_png(png, "render", PngLayout::kGreyLabels, 4096);
}

std::size_t covered(const PngImage& image) {
  std::size_t n = 0;
  for (std::uint8_t g : image.bytes) n += g < 255 ? 1 : 0;
  return n;
}

// The picture scales the mesh's larger extent to (1 - 2 * 0.06) of the side (render.cpp's
// margin), so a sphere's disk has that diameter whatever its radius.
constexpr double kFill = 1 - 2 * 0.06;

TEST(RenderMesh, ASpheresSilhouetteIsTheDiskOfItsDiameter) {
  const RenderParams params{200, 50};
  const PngImage image = decoded(render_mesh_png(make_icosphere(0.03, 4), params));
  ASSERT_EQ(image.width, 200);
  ASSERT_EQ(image.channels, 1);
  const double radius_px = kFill * 200 / 2;
  const double disk = std::numbers::pi * radius_px * radius_px;
  // Tolerance: the icosphere's polygon loses about 0.3% of the disk at 4 subdivisions and the
  // pixel boundary adds or takes about one pixel's ring (2 pi r / area = 2.3%).
  EXPECT_NEAR(static_cast<double>(covered(image)) / disk, 1.0, 0.03);
  // Corners are background: the margin keeps the disk inside.
  EXPECT_EQ(image.bytes[0], 255);
  EXPECT_EQ(image.bytes[199], 255);
  // A light at the eye is brightest where the surface faces it: the disk's centre.
  const std::uint8_t centre = image.bytes[100 * 200 + 100];
  const std::uint8_t near_rim = image.bytes[100 * 200 + 100 + static_cast<int>(0.95 * radius_px)];
  EXPECT_GT(centre, 225);
  EXPECT_LT(near_rim, centre - 60);
}

TEST(RenderMesh, ProportionsSurviveAndTheTiltShowsTheSide) {
  // An ellipsoid 2:1 along x seen from the camera (no tilt): the silhouette is an ellipse of
  // axes ratio 2, filling the side along x.
  const Mesh ellipsoid = make_ellipsoid(0.04, 0.02, 0.01, 4);
  const PngImage flat = decoded(render_mesh_png(ellipsoid, {160, 0}));
  const double a = kFill * 160 / 2, b = a / 2;
  // Tolerance as for the sphere, the ring relative to the ellipse's smaller area.
  EXPECT_NEAR(static_cast<double>(covered(flat)) / (std::numbers::pi * a * b), 1.0, 0.05);
  // Turned 90 degrees about x, the eye looks along the old y axis: the silhouette spans x
  // (0.08 m) and z (0.02 m), an ellipse of ratio 4.
  const PngImage side = decoded(render_mesh_png(ellipsoid, {160, 90}));
  EXPECT_NEAR(static_cast<double>(covered(side)) / (std::numbers::pi * a * a / 4), 1.0, 0.07);
}

TEST(RenderMesh, AnOpenMeshShowsItsInsideDark) {
  // Half of a sphere's faces (those with z < 0 at their centroid) removed: seen from the
  // camera (looking along +z), the remaining far half's inside faces the eye.
  Mesh sphere = make_icosphere(0.03, 3);
  Mesh bowl;
  bowl.vertices = sphere.vertices;
  for (const Triangle& f : sphere.faces) {
    const double z = (sphere.vertices[f[0]] + sphere.vertices[f[1]] + sphere.vertices[f[2]]).z();
    if (z > 0) bowl.faces.push_back(f);
  }
  const PngImage image = decoded(render_mesh_png(bowl, {120, 0}));
  EXPECT_LT(image.bytes[60 * 120 + 60], 70);  // render.cpp's back faces stay under 60 + rounding
}

TEST(RenderMesh, BadMeshesAreRefused) {
  EXPECT_THROW(render_mesh_png(Mesh{}), Error);
  Mesh nan = make_icosphere(0.03, 1);
  nan.vertices[0].x() = NAN;
  EXPECT_THROW(render_mesh_png(nan), Error);
  EXPECT_THROW(render_mesh_png(make_icosphere(0.03, 1), {4, 0}), Error);
}

TEST(RenderMesh, TheSvgCarriesThePictureInline) {
  const std::string png = render_mesh_png(make_icosphere(0.03, 2), {64, 0});
  const std::string svg = png_svg(png, 64, "a <sphere>");
  EXPECT_NE(svg.find("href=\"data:image/png;base64,iVBORw0KGgo"), std::string::npos);  // PNG magic
  EXPECT_NE(svg.find("<title>a &lt;sphere&gt;</title>"), std::string::npos);
  EXPECT_EQ(svg.find("://", svg.find("data:")), std::string::npos);
}

}  // namespace
}  // namespace fruitmesh::report
