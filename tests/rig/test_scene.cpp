// Fruit on the table: volume, centroid and long axis against analytic shapes; the lying pose
// (long axis near horizontal, lowest point on z = 0); and piles, checked for interpenetration
// by brute-force edge-triangle crossing and point-in-mesh parity, and for support; the settled
// pose a rest of the mesh; rows with their gap.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/primitives.hpp"
#include "fruitmesh/core/rest.hpp"
#include "fruitmesh/rig/camera.hpp"
#include "fruitmesh/rig/pile.hpp"
#include "fruitmesh/rig/scene.hpp"
#include "fruitmesh/rig/synthetic.hpp"
#include "rig/rig_test_support.hpp"

namespace fruitmesh::rig {
namespace {

TEST(Scene, MassPropertiesOfAnOffsetEllipsoid) {
  Mesh mesh = make_ellipsoid(0.03, 0.02, 0.015, 4);
  const Vec3 offset(0.1, -0.05, 0.2);
  for (Vec3& v : mesh.vertices) v += offset;
  const MassProperties m = mass_properties(mesh);
  // Inscribed mesh: volume a little below 4/3 pi abc (subdivision 4: 0.22% below).
  const double analytic = 4.0 / 3.0 * std::numbers::pi * 0.03 * 0.02 * 0.015;
  EXPECT_NEAR(m.volume_m3, analytic, 3e-3 * analytic);
  EXPECT_LT(m.volume_m3, analytic);
  // Symmetric about its centre: the centroid is there to rounding.
  EXPECT_NEAR((m.centroid - offset).norm(), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(m.long_axis.x()), 1.0, 1e-9);  // the 3 cm semi-axis
}

TEST(Scene, OpenMeshIsRefused) {
  Mesh mesh = make_icosphere(0.02, 2);
  mesh.faces.pop_back();
  EXPECT_THROW(mass_properties(mesh), Error);
  EXPECT_THROW(lying_pose(mesh), Error);
}

// Synthetic fruit `index` of the default seed: strawberries at even indices, pears at odd.
Mesh strawberry_or_pear(int index) {
  SyntheticParams params;
  params.index = index;
  params.kind = index % 2 == 0 ? FruitKind::kStrawberry : FruitKind::kPear;
  return make_synthetic_fruit(params).model.mesh;
}

TEST(Scene, LyingPoseKeepsTheLongAxisNearHorizontalAndTouchesTheTable) {
  for (int index = 0; index < 6; ++index) {
    const Mesh mesh = strawberry_or_pear(index);
    const MassProperties mass = mass_properties(mesh);
    const LyingPose pose = lying_pose(mesh);
    const Vec3 axis_world = pose.R_world_model * mass.long_axis;
    const double tilt = std::asin(std::abs(axis_world.z())) * 180.0 / std::numbers::pi;
    EXPECT_LE(tilt, LyingPoseParams{}.max_tilt_deg + 1e-9) << index;
    EXPECT_NEAR(std::abs(tilt), std::abs(pose.tilt_deg), 1e-6) << index;
    const Mat4 T = place_on_table(mesh, mass.centroid, pose.R_world_model, 0.9, 0.02, 0.03);
    double lowest = std::numeric_limits<double>::infinity();
    for (const Vec3& v : mesh.vertices) lowest = std::min(lowest, transform_point(T, v).z());
    EXPECT_NEAR(lowest, 0.0, 1e-15) << index;
    const Vec3 c = transform_point(T, mass.centroid);
    EXPECT_NEAR(c.x(), 0.02, 1e-15);
    EXPECT_NEAR(c.y(), 0.03, 1e-15);
    EXPECT_NEAR(c.z(), pose.centroid_height_m, 1e-12);
    // Lying on its side: the centroid sits lower than standing on either end would put it.
    double lowest_end = std::numeric_limits<double>::infinity();
    for (const double sign : {-1.0, 1.0}) {
      double h = -std::numeric_limits<double>::infinity();
      for (const Vec3& v : mesh.vertices)
        h = std::max(h, sign * (v - mass.centroid).dot(mass.long_axis));
      lowest_end = std::min(lowest_end, h);
    }
    EXPECT_LT(pose.centroid_height_m, lowest_end) << index;
  }
}

/// Brute force: does any edge of a cross any triangle of b (or the reverse)? Triangles are
/// skipped only when their bounding box misses the edge's.
bool meshes_cross(const Mesh& a, const Mesh& b) {
  std::vector<Eigen::AlignedBox3d> boxes;
  for (const auto& f : b.faces) {
    Eigen::AlignedBox3d box;
    for (const auto i : f) box.extend(b.vertices[i]);
    boxes.push_back(box);
  }
  for (const auto& f : a.faces) {
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = a.vertices[f[k]];
      const Vec3& q = a.vertices[f[(k + 1) % 3]];
      Eigen::AlignedBox3d edge;
      edge.extend(p);
      edge.extend(q);
      for (std::size_t t = 0; t < b.faces.size(); ++t) {
        if (!boxes[t].intersects(edge)) continue;
        const auto& g = b.faces[t];
        if (test::segment_crosses_triangle(p, q, b.vertices[g[0]], b.vertices[g[1]],
                                           b.vertices[g[2]])) {
          return true;
        }
      }
    }
  }
  return false;
}

TEST(Pile, FruitsDoNotInterpenetrateAndEachRestsOnSomething) {
  // Coarse synthetic fruit (1536 triangles) keep the brute-force checks fast.
  std::vector<Mesh> models;
  for (int index = 0; index < 3; ++index) {
    SyntheticParams params;
    params.index = index;
    params.rings = 24;
    params.segments = 32;
    models.push_back(make_synthetic_fruit(params).model.mesh);
  }
  std::vector<const Mesh*> drop;
  for (int copy = 0; copy < 2; ++copy) {
    for (const Mesh& m : models) drop.push_back(&m);
  }
  PileParams params;
  params.seed = 1;
  const PileResult pile = build_pile(drop, params);
  ASSERT_EQ(pile.T_world_model.size(), drop.size());
  std::vector<Mesh> world;
  for (std::size_t i = 0; i < drop.size(); ++i)
    world.push_back(transform_mesh(*drop[i], pile.T_world_model[i]));

  std::size_t on_fruit = 0;
  for (std::size_t i = 0; i < world.size(); ++i) {
    double lowest = std::numeric_limits<double>::infinity();
    for (const Vec3& v : world[i].vertices) lowest = std::min(lowest, v.z());
    EXPECT_GE(lowest, -1e-12) << "fruit " << i << " is below the table";
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_FALSE(meshes_cross(world[i], world[j])) << i << " crosses " << j;
      EXPECT_FALSE(meshes_cross(world[j], world[i])) << j << " crosses " << i;
      EXPECT_FALSE(test::inside(world[j], world[i].vertices[0])) << i << " inside " << j;
      EXPECT_FALSE(test::inside(world[i], world[j].vertices[0])) << j << " inside " << i;
    }
    // Support: on the table (lowest point at z = 0) or within the recorded gap of the fruit
    // it fell on, measured as vertex-to-triangle distance both ways.
    if (pile.rests_on[i] < 0) {
      EXPECT_NEAR(lowest, 0.0, 1e-12) << "fruit " << i;
      continue;
    }
    ++on_fruit;
    const auto below = static_cast<std::size_t>(pile.rests_on[i]);
    ASSERT_LT(below, i);
    const test::MeshDistance to_below(world[below], 0.004, 1e-3);
    const test::MeshDistance to_this(world[i], 0.004, 1e-3);
    double gap = std::numeric_limits<double>::infinity();
    for (const Vec3& v : world[i].vertices) gap = std::min(gap, to_below.distance(v));
    for (const Vec3& v : world[below].vertices) gap = std::min(gap, to_this.distance(v));
    // The clearance is left along z, so the shortest distance is at most that; Embree's float
    // geometry finds the contact to a few 1e-9 m. A fruit lifted off an edge-edge crossing
    // stands off by at most its lifts, which stay far below 0.1 mm.
    EXPECT_GT(gap, 0.0) << "fruit " << i;
    if (pile.gap_m[i] == params.clearance_m) {
      EXPECT_LE(gap, pile.gap_m[i] + 1e-8) << "fruit " << i;
    }
    EXPECT_LT(gap, 1e-4) << "fruit " << i;
  }
  EXPECT_GT(on_fruit, 0u) << "the pile should stack at least one fruit on another";
  // Reproducible.
  const PileResult again = build_pile(drop, params);
  for (std::size_t i = 0; i < drop.size(); ++i)
    EXPECT_EQ(again.T_world_model[i], pile.T_world_model[i]);
}

TEST(Scene, SettledLyingPoseIsARestOfTheMesh) {
  // Rolled downhill from the grid's pose, the fruit lies at a local minimum of its centroid
  // height: rolling again does not move it (to the descent's tolerance), and it lies no higher
  // than the grid's pose.
  for (int index = 0; index < 4; ++index) {
    const Mesh mesh = strawberry_or_pear(index);
    const MassProperties mass = mass_properties(mesh);
    LyingPoseParams settle;
    settle.settle = true;
    const LyingPose grid = lying_pose(mesh);
    const LyingPose rest = lying_pose(mesh, settle);
    EXPECT_LE(rest.centroid_height_m, grid.centroid_height_m + 1e-12) << index;
    const Vec3 down = rest.R_world_model.transpose() * -Vec3::UnitZ();
    EXPECT_NEAR(rest_height(mesh.vertices, mass.centroid, down), rest.centroid_height_m, 1e-12);
    constexpr double kRestRepeatRad = 1e-4;  // ten times the descent's stopping step
    EXPECT_GT(roll_to_rest(mesh.vertices, mass.centroid, down).dot(down), std::cos(kRestRepeatRad))
        << index;
  }
}

TEST(Pile, RowLiesOnTheTableWithTheGapBetweenNeighbours) {
  SyntheticParams sp;
  sp.kind = FruitKind::kPear;
  sp.rings = 24;
  sp.segments = 32;
  const Mesh pear = make_synthetic_fruit(sp).model.mesh;
  const std::vector<const Mesh*> row(4, &pear);
  PileParams params;
  params.seed = 3;
  params.row_gap_m = 0.004;
  const PileResult built = build_pile(row, params);
  ASSERT_EQ(built.T_world_model.size(), row.size());
  std::vector<Mesh> world;
  for (const Mat4& T : built.T_world_model) world.push_back(transform_mesh(pear, T));
  double previous_x = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < world.size(); ++i) {
    EXPECT_EQ(built.rests_on[i], -1) << i;
    double lowest = std::numeric_limits<double>::infinity();
    for (const Vec3& v : world[i].vertices) lowest = std::min(lowest, v.z());
    EXPECT_NEAR(lowest, 0.0, 1e-12) << i;
    const double x = transform_point(built.T_world_model[i], mass_properties(pear).centroid).x();
    EXPECT_GT(x, previous_x) << i;  // in order along +x
    previous_x = x;
    if (i == 0) continue;
    // The gap is left along x between a vertex of one and a triangle of the other, so the
    // shortest vertex-to-triangle distance, both ways, is at most that, and not much less for
    // fruit of this size (their facing sides are nearly vertical there).
    const test::MeshDistance to_previous(world[i - 1], 0.004, 0.01);
    const test::MeshDistance to_this(world[i], 0.004, 0.01);
    double gap = std::numeric_limits<double>::infinity();
    for (const Vec3& v : world[i].vertices) gap = std::min(gap, to_previous.distance(v));
    for (const Vec3& v : world[i - 1].vertices) gap = std::min(gap, to_this.distance(v));
    EXPECT_LE(gap, params.row_gap_m + 1e-6) << i;
    EXPECT_GT(gap, 0.5 * params.row_gap_m) << i;
    EXPECT_FALSE(meshes_cross(world[i], world[i - 1])) << i;
  }
  PileParams bad = params;
  bad.row_gap_m = -0.001;
  EXPECT_THROW(build_pile(row, bad), Error);
}

TEST(Pile, BadInputIsRefused) {
  EXPECT_THROW(build_pile({}), Error);
  Mesh open = make_icosphere(0.02, 1);
  open.faces.pop_back();
  EXPECT_THROW(build_pile({&open}), Error);
}

}  // namespace
}  // namespace fruitmesh::rig
