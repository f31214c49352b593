// Clouds from all sides: the samples lie on the surface, spread by area, carry the noise asked
// for, and the dataset's poses put them where the truth mesh is; the CLI refuses what does not
// go with it.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "fruitmesh/core/cloud_io.hpp"
#include "fruitmesh/core/dataset.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/core/primitives.hpp"
#include "fruitmesh/rig/all_sides.hpp"
#include "test_support.hpp"

namespace fruitmesh::rig {
namespace {

using fruitmesh::test::run_command;
using fruitmesh::test::TempDir;

TEST(AllSides, SamplesLieOnTheSurfaceSpreadByArea) {
  // A 40 x 20 x 10 mm box: its faces' areas are 8, 4 and 2 cm^2 (each twice), so of the
  // samples 8/28, 4/28 and 2/28 fall on each face of a pair.
  const Mesh box = make_box(0.04, 0.02, 0.01);
  const PointCloud exact = sample_all_sides(box, 28000, 0.0, 3);
  std::size_t on_x = 0, on_y = 0, on_z = 0;
  for (const Vec3& p : exact.points) {
    // Each sample lies on a face: one coordinate at the half-size, the others within.
    const bool x = std::abs(std::abs(p.x()) - 0.02) < 1e-12,
               y = std::abs(std::abs(p.y()) - 0.01) < 1e-12,
               z = std::abs(std::abs(p.z()) - 0.005) < 1e-12;
    ASSERT_TRUE(x || y || z) << p.transpose();
    on_x += x;
    on_y += y;
    on_z += z;
  }
  // Binomial counts: sd about sqrt(28000 * 2/28 * 26/28) = 43 for the smallest; 5 sd allowed.
  EXPECT_NEAR(static_cast<double>(on_x), 28000.0 * 4 / 28, 250);   // the 2 x 1 cm faces
  EXPECT_NEAR(static_cast<double>(on_y), 28000.0 * 8 / 28, 250);   // the 4 x 1 cm faces
  EXPECT_NEAR(static_cast<double>(on_z), 28000.0 * 16 / 28, 250);  // the 4 x 2 cm faces

  // On a sphere, the noise is the sigma asked for: the radial residual's sd.
  const double radius = 0.03, sigma = 0.0005;
  const PointCloud noisy = sample_all_sides(make_icosphere(radius, 5), 20000, sigma, 4);
  double sum2 = 0;
  for (const Vec3& p : noisy.points) sum2 += std::pow(p.norm() - radius, 2);
  // The icosphere's faces sit up to 0.02 mm inside the sphere at 5 subdivisions; the sd of a
  // 20,000-sample sd is 0.5%: 3% allowed.
  EXPECT_NEAR(std::sqrt(sum2 / static_cast<double>(noisy.size())), sigma, 0.03 * sigma);
  // The same seed, the same points.
  EXPECT_EQ(sample_all_sides(box, 100, 0.001, 9).points,
            sample_all_sides(box, 100, 0.001, 9).points);
}

TEST(AllSides, BadRequestsAreRefused) {
  const Mesh box = make_box(0.04, 0.02, 0.01);
  EXPECT_THROW(sample_all_sides(box, 0, 0.0, 1), Error);
  EXPECT_THROW(sample_all_sides(box, 10, -1.0, 1), Error);
  EXPECT_THROW(sample_all_sides(Mesh{}, 10, 0.0, 1), Error);
}

TEST(AllSidesCli, TheDatasetsPosesPutTheCloudOnItsMesh) {
  TempDir dir;
  const std::string mesh = (test::source_dir() / "meshes" / "strawberry.ply").string();
  const auto r = run_command("scan " + mesh + " --all-sides 5000 --all-sides-sigma-mm 0 --out " +
                             (dir / "set").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const CsvTable manifest = read_csv(dir / "set" / "manifest.csv");
  ASSERT_EQ(manifest.rows.size(), 1u);
  const std::string file = manifest.rows[0][0];
  const PointCloud cloud = read_cloud(dir / "set" / file).cloud;
  EXPECT_EQ(cloud.size(), 5000u);
  std::ifstream poses_file(dir / "set" / "poses.json");
  const auto poses = nlohmann::json::parse(poses_file);
  const auto& object = poses.at(file).at("objects").at(0);
  Mat4 T;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) T(i, j) = object.at("T_camera_model").at(i).at(j).get<double>();
  }
  // Without noise every point, taken back to the model, lies on the truth mesh's surface:
  // inside its bounding box grown by the float32 rounding of the cloud file.
  const Mesh truth = read_mesh(dir / "set" / object.at("mesh").get<std::string>()).mesh;
  Vec3 lo = truth.vertices[0], hi = lo;
  for (const Vec3& v : truth.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  constexpr double kFloat32RoundingM = 1e-6;
  const Mat4 T_model_camera = rigid_inverse(T);
  for (const Vec3& p : cloud.points) {
    const Vec3 q = transform_point(T_model_camera, p);
    ASSERT_TRUE((q.array() >= lo.array() - kFloat32RoundingM).all() &&
                (q.array() <= hi.array() + kFloat32RoundingM).all())
        << q.transpose();
  }
  // Camera views' options do not go with it.
  const auto bad =
      run_command("scan " + mesh + " --all-sides 5000 --pile 2 --out " + (dir / "bad").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--all-sides"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad" / "manifest.csv"));
}

}  // namespace
}  // namespace fruitmesh::rig
