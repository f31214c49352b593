// The ray-casting volume against the exact volume of the same meshes, its odd-ray report on an
// open mesh, and the inside test on a sphere with and without a hole.

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/core/primitives.hpp"
#include "fruitmesh/volume/exact_volume.hpp"
#include "fruitmesh/volume/ray_volume.hpp"
#include "test_support.hpp"

namespace fruitmesh {
namespace {

// The acceptance bound at the default resolution: the grid integral's error comes from the
// cells cut by the silhouette and is measured at ~1e-4 or below on these meshes (docs/audit.md).
constexpr double kRaysRelTol = 1e-3;

TEST(RayVolume, MatchesTheExactVolumeOfEveryReferenceMeshAtTheDefaultResolution) {
  for (const char* name :
       {"sphere.ply", "ellipsoid.ply", "box.ply", "cylinder.ply", "strawberry.ply", "pear.ply"}) {
    const Mesh mesh = read_mesh(test::source_dir() / "meshes" / name).mesh;
    const double exact = exact_volume_m3(mesh);
    const RayVolumeResult r = ray_volume(mesh);
    EXPECT_NEAR(r.volume_m3, exact, kRaysRelTol * exact) << name;
    EXPECT_EQ(r.odd_rays, 0u) << name;
    EXPECT_GT(r.rays_hit, r.rays / 2) << name;
  }
}

TEST(RayVolume, AnAxisAlignedBoxIsExactAndThreadsChangeNothing) {
  // Every ray crosses the box's full height, and the grid covers its footprint exactly: only
  // rounding remains. Grazing hits on the face diagonals are merged, not double-counted.
  constexpr double kBoxRelTol = 1e-12;
  const Mesh box = make_box(0.06, 0.04, 0.03);
  RayVolumeParams params;
  params.resolution = 300;
  const RayVolumeResult one = ray_volume(box, params);
  EXPECT_NEAR(one.volume_m3, 0.06 * 0.04 * 0.03, kBoxRelTol * 7.2e-5);
  params.threads = 2;
  EXPECT_EQ(ray_volume(box, params).volume_m3, one.volume_m3);
}

TEST(RayVolume, ReportsOddRaysOfAnOpenMesh) {
  Mesh open = make_icosphere(0.03, 3);
  open.faces.erase(open.faces.begin(), open.faces.begin() + 40);
  RayVolumeParams params;
  params.resolution = 200;
  EXPECT_GT(ray_volume(open, params).odd_rays, 0u);
  EXPECT_THROW(ray_volume(Mesh{}), Error);
  params.resolution = 0;
  EXPECT_THROW(ray_volume(make_box(1, 1, 1), params), Error);
}

/// Faces of the icosphere whose centroid lies within `radius` of the north pole: a hole.
Mesh punch_hole(const Mesh& sphere, double radius_m, double sphere_radius_m) {
  Mesh holed = sphere;
  holed.faces.clear();
  const Vec3 pole(0, 0, sphere_radius_m);
  for (const Triangle& t : sphere.faces) {
    const Vec3 c = (sphere.vertices[t[0]] + sphere.vertices[t[1]] + sphere.vertices[t[2]]) / 3;
    if ((c - pole).norm() > radius_m) holed.faces.push_back(t);
  }
  return holed;
}

TEST(PointInside, AgreesWithTheSphereWithAndWithoutAHole) {
  constexpr double kRadius = 0.03;
  const Mesh sphere = make_icosphere(kRadius, 4);
  // 4 mm across: the hole of a mesh that lost a few faces, not a cut-off end.
  const Mesh holed = punch_hole(sphere, 0.004, kRadius);
  ASSERT_LT(holed.faces.size(), sphere.faces.size());
  const RayCaster whole(sphere);
  const RayCaster leaky(holed);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coordinate(-1.5 * kRadius, 1.5 * kRadius);
  // Points within 1 mm of the surface are left out: the inscribed mesh sits up to 0.04 mm
  // inside the sphere, and a point that close to the hole sees it from most directions.
  constexpr double kMarginM = 1e-3;
  int tested = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p(coordinate(rng), coordinate(rng), coordinate(rng));
    if (std::abs(p.norm() - kRadius) < kMarginM) continue;
    const bool truth = p.norm() < kRadius;
    EXPECT_EQ(whole.inside(p).inside, truth) << p.transpose();
    EXPECT_EQ(leaky.inside(p).inside, truth) << p.transpose();
    ++tested;
  }
  EXPECT_GT(tested, 1500);
  EXPECT_TRUE(point_inside(holed, Vec3::Zero()));
  EXPECT_FALSE(point_inside(holed, Vec3(0, 0, 2 * kRadius)));
}

TEST(PointInside, OutvotesTheDirectionsThatLeaveThroughTheHole) {
  constexpr double kRadius = 0.03;
  // A wide hole (2/3 of the radius) around the pole: a point just under it escapes through the
  // hole along some of the 7 directions, yet most still see the wall.
  const RayCaster leaky(punch_hole(make_icosphere(kRadius, 4), 0.02, kRadius));
  const InsideResult r = leaky.inside(Vec3(0, 0, 0.02));
  EXPECT_TRUE(r.inside);
  EXPECT_LT(r.votes_inside, r.directions) << "no direction went through the hole";
}

}  // namespace
}  // namespace fruitmesh
