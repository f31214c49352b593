// Texture-aware model loading: the YCB OBJ+MTL+JPEG meshes, and a small OBJ with a PNG
// texture whose colours are known, sampled at known texture coordinates; unreadable textures
// refused with the file named.

#include <gtest/gtest.h>

#include <memory>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/core/png.hpp"
#include "fruitmesh/rig/model.hpp"
#include "fruitmesh/rig/render.hpp"
#include "test_support.hpp"

namespace fruitmesh::rig {
namespace {

using fruitmesh::test::TempDir;
using fruitmesh::test::write_text;

/// A 2x2 texture: red, green (top row), blue, white (bottom row).
void write_texture(const std::filesystem::path& png) {
  PngImage image;
  image.width = 2;
  image.height = 2;
  image.channels = 3;
  image.bytes = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
  write_file_atomically(png, encode_png(image));
}

/// A closed tetrahedron whose faces all map to one texel area (u, v).
std::string tetrahedron_obj(double u, double v) {
  return "mtllib m.mtl\nv 0 0 0\nv 0.02 0 0\nv 0 0.02 0\nv 0 0 0.02\n"
         "vt " +
         std::to_string(u) + " " + std::to_string(v) +
         "\nf 1/1 3/1 2/1\nf 1/1 2/1 4/1\nf 1/1 4/1 3/1\nf 2/1 3/1 4/1\n";
}

TEST(ModelIo, YcbMeshesCarryTheirTexture) {
  const auto meshes = fruitmesh::test::ycb_meshes();
  if (meshes.empty()) GTEST_SKIP() << "shared/data/ycb is not beside this checkout";
  const FruitModel model = load_fruit_model(meshes.front());
  EXPECT_EQ(model.mesh.num_faces(), 16384u);
  EXPECT_TRUE(model.appearance.textured());
  EXPECT_EQ(model.appearance.uv_faces.size(), model.mesh.num_faces());
  EXPECT_GT(model.appearance.texture.width, 0);
  // The geometry is core's, unchanged.
  EXPECT_EQ(model.mesh.vertices, read_mesh(meshes.front()).mesh.vertices);
}

TEST(ModelIo, TextureColoursAreSampledWithVUp) {
  TempDir dir;
  write_texture(dir / "t.png");
  write_text(dir / "m.mtl", "newmtl a\nmap_Kd t.png\n");
  // v = 0.75 is the top row (OBJ's v grows upward); u = 0.25 the left column: red.
  write_text(dir / "red.obj", tetrahedron_obj(0.25, 0.75));
  write_text(dir / "blue.obj", tetrahedron_obj(0.25, 0.25));
  const FruitModel red = load_fruit_model(dir / "red.obj");
  ASSERT_TRUE(red.appearance.textured());
  EXPECT_EQ(red.appearance.texture.sample(0.25, 0.75), (Rgb8{255, 0, 0}));
  EXPECT_EQ(red.appearance.texture.sample(0.75, 0.75), (Rgb8{0, 255, 0}));
  EXPECT_EQ(red.appearance.texture.sample(0.25, 0.25), (Rgb8{0, 0, 255}));
  // Halfway between the four texel centres: their mean.
  EXPECT_EQ(red.appearance.texture.sample(0.5, 0.5), (Rgb8{128, 128, 128}));
  // Rendered with a headlight from straight above, a face's colour is its texel's, shaded.
  Scene scene;
  Mat4 T = Mat4::Identity();
  T(2, 3) = 0.001;
  scene.objects.push_back(
      {std::make_shared<const FruitModel>(load_fruit_model(dir / "blue.obj")), T});
  const RenderedView view = render_view(
      scene, {sr300_depth_intrinsics(), top_down_camera_pose(Vec3(0.005, 0.005, 0), 0.3, 0)});
  const std::size_t centre = 240 * 640 + 320;
  ASSERT_EQ(view.label[centre], 1);
  EXPECT_EQ(view.rgb[centre].r, 0);
  EXPECT_EQ(view.rgb[centre].g, 0);
  EXPECT_GT(view.rgb[centre].b, 100);
}

TEST(ModelIo, MissingTextureOrBadIndexIsAnError) {
  TempDir dir;
  write_text(dir / "m.mtl", "newmtl a\nmap_Kd missing.png\n");
  write_text(dir / "a.obj", tetrahedron_obj(0.5, 0.5));
  EXPECT_THROW(load_fruit_model(dir / "a.obj"), Error);
  write_text(dir / "b.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n");
  EXPECT_THROW(load_fruit_model(dir / "b.obj"), Error);
  // No mtllib: geometry only, flat colour.
  write_text(dir / "c.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n");
  EXPECT_FALSE(load_fruit_model(dir / "c.obj").appearance.textured());
}

TEST(ModelIo, UnreadableTexturesAreErrorsNamingTheFile) {
  TempDir dir;
  write_text(dir / "a.obj", tetrahedron_obj(0.5, 0.5));
  const auto message_for = [&](const std::string& texture, const std::string& bytes) {
    write_text(dir / texture, bytes);
    write_text(dir / "m.mtl", "newmtl a\nmap_Kd " + texture + "\n");
    testing::internal::CaptureStderr();
    std::string message;
    try {
      load_fruit_model(dir / "a.obj");
    } catch (const Error& e) {
      message = e.what();
    }
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "") << texture;  // libpng, libjpeg silent
    return message;
  };
  EXPECT_NE(message_for("t.gif", "GIF89a")
                .find((dir / "t.gif").string() + ": texture image is neither PNG nor JPEG"),
            std::string::npos);
  write_texture(dir / "t.png");
  const std::string png = fruitmesh::test::read_text(dir / "t.png");
  EXPECT_NE(message_for("half.png", png.substr(0, png.size() / 2))
                .find((dir / "half.png").string() + ": corrupt or truncated PNG"),
            std::string::npos);
  const auto meshes = fruitmesh::test::ycb_meshes();
  if (meshes.empty()) return;
  const std::string jpeg =
      fruitmesh::test::read_text(meshes.front().parent_path() / "texture_map.jpg");
  ASSERT_FALSE(jpeg.empty());
  EXPECT_NE(message_for("half.jpg", jpeg.substr(0, jpeg.size() / 2))
                .find((dir / "half.jpg").string() + ": cannot read the texture JPEG"),
            std::string::npos);
}

}  // namespace
}  // namespace fruitmesh::rig
