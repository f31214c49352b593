// Self-intersection on boxes that overlap or not, and repair of a mesh with every defect the
// audit names: split vertices, a flipped face, a small hole, degenerate and duplicate faces.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/core/primitives.hpp"
#include "fruitmesh/volume/exact_volume.hpp"
#include "fruitmesh/volume/mesh_repair.hpp"
#include "fruitmesh/volume/tetgen_volume.hpp"
#include "test_support.hpp"

namespace fruitmesh {
namespace {

std::size_t change_count(const RepairResult& r, const std::string& kind) {
  const auto it = std::find_if(r.changes.begin(), r.changes.end(),
                               [&](const RepairChange& c) { return c.kind == kind; });
  return it == r.changes.end() ? 0 : it->count;
}

TEST(SelfIntersects, OverlappingBoxesDoAndSeparateOnesDoNot) {
  const Mesh box = make_box(0.02, 0.02, 0.02);
  EXPECT_TRUE(self_intersects(test::merged(box, box, Vec3(0.01, 0.013, 0.007))));
  EXPECT_FALSE(self_intersects(test::merged(box, box, Vec3(0.05, 0, 0))));
  EXPECT_FALSE(self_intersects(make_icosphere(0.03, 3)));
  // Boxes sharing a face's plane but not its interior touch without crossing.
  EXPECT_FALSE(self_intersects(test::merged(box, box, Vec3(0.02, 0.03, 0))));
  // One face twice overlaps itself entirely.
  Mesh doubled = box;
  doubled.faces.push_back(box.faces.front());
  EXPECT_TRUE(self_intersects(doubled));
  EXPECT_THROW(self_intersects(Mesh{}), Error);
}

// Faces are compared by the positions of their corners: a face whose corners repeat a position
// bounds nothing and is left out, even when another face collapses onto the same point or
// segment; a face on three distinct points in a line has zero area and counts as crossing.
TEST(SelfIntersects, FacesCollapsedByPositionAreLeftOutAndAFlatFaceCrosses) {
  Mesh collapsed;  // one triangle, and two faces whose three corners are all at (2, 2, 2)
  collapsed.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0),
                        Vec3(2, 2, 2), Vec3(2, 2, 2), Vec3(2, 2, 2)};
  collapsed.faces = {{0, 1, 2}, {3, 4, 5}, {3, 5, 4}};
  EXPECT_FALSE(self_intersects(collapsed));
  // Two faces with two corners at one position, the third at another: both collapse to one
  // segment.
  collapsed.vertices.push_back(Vec3(3, 3, 3));
  collapsed.faces = {{0, 1, 2}, {3, 4, 6}, {4, 3, 6}};
  EXPECT_FALSE(self_intersects(collapsed));

  Mesh flat;
  flat.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(2, 0, 0)};
  flat.faces = {{0, 1, 2}, {0, 3, 1}};
  EXPECT_TRUE(self_intersects(flat));
}

TEST(RepairMesh, WeldsFlipsFillsAndDropsEachCounted) {
  const Mesh sphere = make_icosphere(0.03, 3);
  const double volume = exact_volume_m3(sphere);
  // A triangle soup (three vertices per face, as an STL exporter would write), one face
  // reversed, one face removed (a 3-edge hole), one face repeated and one degenerate.
  Mesh broken;
  for (const Triangle& t : sphere.faces) {
    const auto base = static_cast<std::uint32_t>(broken.vertices.size());
    for (const std::uint32_t v : t) broken.vertices.push_back(sphere.vertices[v]);
    broken.faces.push_back({base, base + 1, base + 2});
  }
  std::swap(broken.faces[10][1], broken.faces[10][2]);
  broken.faces.erase(broken.faces.begin() + 500);
  broken.faces.push_back(broken.faces[20]);
  broken.faces.push_back({0, 0, 1});

  const RepairResult r = repair_mesh(broken);
  EXPECT_EQ(change_count(r, "weld"), broken.vertices.size() - sphere.vertices.size());
  EXPECT_EQ(change_count(r, "faces_flipped"), 1u);
  EXPECT_EQ(change_count(r, "holes_filled"), 1u);
  EXPECT_EQ(change_count(r, "duplicate_faces"), 1u);
  EXPECT_EQ(change_count(r, "degenerate_faces"), 1u);
  EXPECT_EQ(r.holes_left, 0u);
  for (const RepairChange& c : r.changes) EXPECT_FALSE(c.description.empty()) << c.kind;

  const MeshTopology t = analyze_topology(r.mesh);
  EXPECT_TRUE(t.closed && t.manifold && t.oriented);
  EXPECT_EQ(t.genus, 0);
  EXPECT_EQ(r.mesh.faces.size(), sphere.faces.size());
  // The removed face was flat and its hole is three edges: the patch is that very triangle.
  constexpr double kSameVolumeRelTol = 1e-12;
  EXPECT_NEAR(exact_volume_m3(r.mesh), volume, kSameVolumeRelTol * volume);
}

TEST(RepairMesh, TurnsAnInsideOutMeshOutwardAndLeavesLargeHoles) {
  Mesh inverted = make_icosphere(0.03, 2);
  for (Triangle& t : inverted.faces) std::swap(t[1], t[2]);
  const RepairResult r = repair_mesh(inverted);
  EXPECT_EQ(change_count(r, "faces_flipped"), inverted.faces.size());
  EXPECT_GT(exact_volume_m3(r.mesh), 0);

  // Cutting the sphere in half leaves a rim of many edges: not a small hole.
  Mesh half = make_icosphere(0.03, 3);
  std::erase_if(half.faces, [&](const Triangle& f) { return half.vertices[f[0]].z() > 0; });
  RepairParams params;
  params.max_hole_edges = 16;
  const RepairResult open = repair_mesh(half, params);
  EXPECT_EQ(open.holes_left, 1u);
  EXPECT_EQ(change_count(open, "holes_filled"), 0u);
  EXPECT_FALSE(analyze_topology(open.mesh).closed);
}

// Two tetrahedra touching at the corner (1, 0, 0), the second one inside out. Splitting the
// pinched corner leaves two copies of that point: a touch, not a crossing, for the repair as for
// the audit, so the repair orients each tetrahedron outward by nesting.
TEST(RepairMesh, TakesTwoShellsTouchingAtACornerForATouchAndOrientsBoth) {
  Mesh touching;
  touching.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1),
                       Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(2, 1, 0), Vec3(2, 0, 1)};
  touching.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3},   // outward
                    {4, 5, 6}, {4, 7, 5}, {4, 6, 7}, {5, 7, 6}};  // inward
  ASSERT_FALSE(self_intersects(touching));
  const RepairResult r = repair_mesh(touching);
  EXPECT_EQ(change_count(r, "weld"), 1u);
  EXPECT_EQ(change_count(r, "split_non_manifold_vertices"), 1u);
  EXPECT_FALSE(r.self_intersections_left);
  EXPECT_EQ(change_count(r, "faces_flipped"), 4u);  // the second tetrahedron's
  EXPECT_FALSE(self_intersects(r.mesh));
  const MeshTopology t = analyze_topology(r.mesh);
  EXPECT_TRUE(t.closed && t.manifold && t.oriented);
  // Each tetrahedron holds 1/6 m^3; the exact volume is rounded once.
  constexpr double kBothTetrahedraM3 = 2.0 / 6;
  constexpr double kOneRoundingM3 = 1e-16;
  EXPECT_NEAR(exact_volume_m3(r.mesh), kBothTetrahedraM3, kOneRoundingM3);
}

// tests/data/volume/README.md: two border cycles, of which triangulate_hole patches one and
// leaves the other as it was; holes_left is what the result has open, not what was not tried.
TEST(RepairMesh, CountsAHoleItCannotPatchAsLeft) {
  const Mesh mesh =
      read_mesh(test::source_dir() / "tests" / "data" / "volume" / "cube_and_corner_tetra.off")
          .mesh;
  const RepairResult r = repair_mesh(mesh);
  EXPECT_EQ(change_count(r, "holes_filled"), 1u);
  EXPECT_EQ(r.holes_left, 1u);
  const MeshTopology t = analyze_topology(r.mesh);
  EXPECT_FALSE(t.closed);
  EXPECT_EQ(t.boundary_edges, 6u);
}

TEST(RepairMesh, ClosesTheYcbPearsCoincidentVertices) {
  const Mesh mesh = read_mesh(test::ycb_mesh("016_pear")).mesh;
  const RepairResult r = repair_mesh(mesh);
  // data/ycb/README.md: two pairs of coincident vertices, 4 degenerate faces once
  // welded.
  EXPECT_EQ(change_count(r, "weld"), 2u);
  EXPECT_EQ(change_count(r, "degenerate_faces"), 4u);
  // ... and two pairs of faces on the same vertices in opposite directions, zero-volume fins
  // that overlap themselves until they are dropped.
  EXPECT_EQ(change_count(r, "cancelling_faces"), 4u);
  EXPECT_TRUE(self_intersects(mesh));
  EXPECT_FALSE(self_intersects(r.mesh));
  const MeshTopology t = analyze_topology(r.mesh);
  EXPECT_TRUE(t.closed && t.oriented && t.manifold) << "boundary " << t.boundary_edges;
  // Dropping the slivers removes no volume: each has two corners at one position.
  constexpr double kSliverRelTol = 1e-12;
  const double before = exact_volume_m3(mesh);
  EXPECT_NEAR(exact_volume_m3(r.mesh), before, kSliverRelTol * before);
}

// 015_peach as shipped has faces that really cross (15824 and 15825 through 12206,
// docs/audit.md), so TetGen refuses it. The local remeshing removes the crossing: the result is
// closed, manifold and outward, TetGen fills it, and the three faces' neighbourhood holds so
// little volume that the exact figure moves by 2.5e-13 relative (measured).
TEST(RepairMesh, RemovesTheYcbPeachsCrossingFaces) {
  const Mesh mesh = read_mesh(test::ycb_mesh("015_peach")).mesh;
  ASSERT_TRUE(self_intersects(mesh));
  const RepairResult r = repair_mesh(mesh);
  EXPECT_FALSE(r.self_intersections_left);
  EXPECT_EQ(change_count(r, "self_intersections_removed"), 3u);
  EXPECT_FALSE(self_intersects(r.mesh));
  const MeshTopology t = analyze_topology(r.mesh);
  EXPECT_TRUE(t.closed && t.oriented && t.manifold);
  constexpr double kRemeshRelTol = 1e-9;  // a local remeshing of three faces of 16k
  const double before = exact_volume_m3(mesh), after = exact_volume_m3(r.mesh);
  EXPECT_NEAR(after, before, kRemeshRelTol * before);
  // TetGen's sum equals the exact volume to rounding (docs/audit.md: 2e-16 elsewhere).
  constexpr double kTetgenRelTol = 1e-12;
  EXPECT_NEAR(tetgen_volume(r.mesh).volume_m3, after, kTetgenRelTol * after);
}

}  // namespace
}  // namespace fruitmesh
