// Topology against shapes whose answer is known by construction: a closed box and sphere
// (genus 0), a torus (genus 1), an open box, a flipped face, two components, a non-manifold
// edge, a bow-tie vertex and a degenerate face on an otherwise unused vertex; welding; the
// compensated volume against brute force.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <utility>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/core/primitives.hpp"
#include "test_support.hpp"

namespace fruitmesh {
namespace {

/// A torus as a quad grid on (u, v) split into triangles, outward oriented.
Mesh make_torus(double major, double minor, int nu, int nv) {
  Mesh mesh;
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * std::numbers::pi * i / nu, v = 2 * std::numbers::pi * j / nv;
      mesh.vertices.emplace_back((major + minor * std::cos(v)) * std::cos(u),
                                 (major + minor * std::cos(v)) * std::sin(u), minor * std::sin(v));
    }
  }
  const auto id = [&](int i, int j) {
    return static_cast<std::uint32_t>((i % nu) * nv + (j % nv));
  };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      mesh.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      mesh.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return mesh;
}

TEST(Topology, ClosedGenusZeroShapes) {
  for (const Mesh& mesh : {make_box(1, 2, 3), make_icosphere(1, 3)}) {
    const MeshTopology t = analyze_topology(mesh);
    EXPECT_TRUE(t.closed);
    EXPECT_TRUE(t.manifold);
    EXPECT_TRUE(t.oriented);
    EXPECT_EQ(t.components, 1u);
    ASSERT_TRUE(t.genus.has_value());
    EXPECT_EQ(*t.genus, 0);
    EXPECT_EQ(t.euler_characteristic, 2);
  }
}

TEST(Topology, TorusHasGenusOne) {
  const Mesh torus = make_torus(0.05, 0.02, 24, 12);
  const MeshTopology t = analyze_topology(torus);
  EXPECT_TRUE(t.closed && t.manifold && t.oriented);
  EXPECT_EQ(*t.genus, 1);
  // The torus volume 2 pi^2 R r^2 is approached from below by the inscribed mesh, and its
  // orientation is outward: the brute-force sum is positive.
  EXPECT_GT(test::brute_force_volume_m3(torus), 0);
}

TEST(Topology, OpenFlippedSplitAndNonManifoldMeshes) {
  Mesh open = make_box(1, 1, 1);
  open.faces.pop_back();
  MeshTopology t = analyze_topology(open);
  EXPECT_FALSE(t.closed);
  EXPECT_EQ(t.boundary_edges, 3u);
  EXPECT_FALSE(t.genus.has_value());

  Mesh flipped = make_box(1, 1, 1);
  std::swap(flipped.faces[0][1], flipped.faces[0][2]);
  t = analyze_topology(flipped);
  EXPECT_TRUE(t.closed);
  EXPECT_FALSE(t.oriented);
  EXPECT_EQ(t.misoriented_edges, 3u);

  Mesh two = make_box(1, 1, 1);
  const Mesh other = make_box(1, 1, 1);
  for (const Vec3& v : other.vertices) two.vertices.push_back(v + Vec3(5, 0, 0));
  for (Triangle f : other.faces) {
    for (auto& i : f) i += 8;
    two.faces.push_back(f);
  }
  t = analyze_topology(two);
  EXPECT_EQ(t.components, 2u);
  EXPECT_EQ(*t.genus, 0);

  // Three triangles on one edge (0, 1).
  Mesh fin;
  fin.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1)};
  fin.faces = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  t = analyze_topology(fin);
  EXPECT_EQ(t.non_manifold_edges, 1u);
  EXPECT_FALSE(t.manifold);

  // Two triangles meeting only at vertex 0: a bow-tie.
  Mesh bowtie;
  bowtie.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(-1, 0, 0), Vec3(-1, -1, 0)};
  bowtie.faces = {{0, 1, 2}, {0, 3, 4}};
  t = analyze_topology(bowtie);
  EXPECT_EQ(t.non_manifold_vertices, 1u);
  EXPECT_EQ(t.components, 1u);
}

// A degenerate face joins vertex 3, which no other face uses, to the triangle: the union-find
// root of the one component can land on that unreferenced vertex, and it is still one component.
TEST(Topology, ADegenerateFaceOnAnUnusedVertexLeavesOneComponent) {
  Mesh mesh;
  mesh.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(5, 5, 5)};
  mesh.faces = {{0, 1, 2}, {2, 2, 3}};
  const MeshTopology t = analyze_topology(mesh);
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.degenerate_faces, 1u);
  EXPECT_EQ(t.unreferenced_vertices, 1u);
}

TEST(Weld, MergesOnlyBitIdenticalPositions) {
  Mesh mesh = make_box(1, 1, 1);
  mesh.vertices.push_back(mesh.vertices[0]);                      // exact copy
  mesh.vertices.push_back(mesh.vertices[1] + Vec3(1e-12, 0, 0));  // near, not equal
  mesh.faces[0][0] = 8;
  const WeldResult welded = weld_coincident_vertices(mesh);
  EXPECT_EQ(welded.merged_vertices, 1u);
  EXPECT_EQ(welded.mesh.num_vertices(), 9u);
  EXPECT_TRUE(analyze_topology(welded.mesh).closed);
  EXPECT_FALSE(analyze_topology(mesh).closed);
}

TEST(SignedVolume, MatchesBoxAndBruteForceFarFromTheOrigin) {
  // A box of side 2^-7 m placed 1 km away, all coordinates exact doubles. About the origin
  // each term is ~1e9 times the volume and the plain sum cancels catastrophically; about the
  // first vertex the differences are exact (Sterbenz) and the compensated sum is exact to a
  // few roundings, which 1e-12 relative covers.
  constexpr double kSide = 1.0 / 128;
  constexpr double kVolume = kSide * kSide * kSide;
  Mesh box = make_box(kSide, kSide, kSide);
  EXPECT_NEAR(signed_volume_m3(box), kVolume, kVolume * 1e-14);
  for (Vec3& v : box.vertices) v += Vec3(1024, -1024, 1024);
  EXPECT_NEAR(signed_volume_m3(box), kVolume, kVolume * 1e-12);
  EXPECT_THROW(signed_volume_m3(Mesh{}), Error);
}

TEST(SolidCentroid, OfABoxAndAnEllipsoidAnywhereAndNoneWhenOpen) {
  // A box's centroid is its centre; about the first vertex the terms stay small, so a box a
  // kilometre away keeps it to about 1e-12 of its side.
  constexpr double kSide = 1.0 / 128;
  Mesh box = make_box(kSide, 2 * kSide, 3 * kSide);
  Vec3 centre = Vec3::Zero();
  for (const Vec3& v : box.vertices) centre += v / static_cast<double>(box.vertices.size());
  for (const Vec3& shift : {Vec3::Zero().eval(), Vec3(1024, -1024, 1024)}) {
    Mesh moved = box;
    for (Vec3& v : moved.vertices) v += shift;
    const std::optional<Vec3> c = solid_centroid(moved);
    ASSERT_TRUE(c.has_value());
    EXPECT_LT((*c - (centre + shift)).norm(), 1e-12 * 1024) << shift.transpose();
  }
  // A symmetric closed surface: its centroid is its centre, whatever the tessellation.
  Mesh ellipsoid = make_ellipsoid(0.03, 0.02, 0.01, 3);
  for (Vec3& v : ellipsoid.vertices) v += Vec3(0.1, 0.2, 0.3);
  EXPECT_LT((*solid_centroid(ellipsoid) - Vec3(0.1, 0.2, 0.3)).norm(), 1e-12);
  // Inward, flat or empty: no solid to have a centroid.
  Mesh inward = box;
  for (Triangle& t : inward.faces) std::swap(t[1], t[2]);
  EXPECT_FALSE(solid_centroid(inward).has_value());
  Mesh flat;
  flat.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)};
  flat.faces = {{0, 1, 2}, {1, 3, 2}};
  EXPECT_FALSE(solid_centroid(flat).has_value());
  EXPECT_FALSE(solid_centroid(Mesh{}).has_value());
}

}  // namespace
}  // namespace fruitmesh
