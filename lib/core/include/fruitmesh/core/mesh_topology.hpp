#pragma once
/// \file
/// What a mesh is: closed, manifold, consistently oriented, how many components, which genus;
/// and its signed volume by compensated summation (the exact figure is in fruitmesh/volume).

#include <cstddef>
#include <optional>

#include "fruitmesh/core/mesh.hpp"

namespace fruitmesh {

/// Topology of a mesh, by vertex index (two vertices at one position are two vertices).
struct MeshTopology {
  std::size_t vertices = 0;
  std::size_t faces = 0;
  std::size_t unreferenced_vertices = 0;  ///< vertices no face uses
  std::size_t degenerate_faces = 0;       ///< faces that repeat a vertex index
  std::size_t boundary_edges = 0;         ///< edges of exactly one face
  std::size_t non_manifold_edges = 0;     ///< edges of three or more faces
  std::size_t non_manifold_vertices = 0;  ///< vertices whose faces form several fans
  std::size_t misoriented_edges = 0;      ///< two-face edges run the same way by both faces
  std::size_t components = 0;             ///< face sets connected through shared vertices
  long euler_characteristic = 0;          ///< V - E + F over referenced vertices
  bool closed = false;                    ///< no boundary edge (and at least one face)
  bool manifold = false;                  ///< no non-manifold edge or vertex, no degenerate face
  bool oriented = false;                  ///< every two-face edge is run in opposite directions
  std::optional<long> genus;  ///< sum over components; set only for closed oriented manifolds
};

MeshTopology analyze_topology(const Mesh& mesh);

/// Vertices that share a position with an earlier vertex, and the mesh with them merged.
struct WeldResult {
  Mesh mesh;                        ///< faces re-indexed to the first vertex at each position
  std::size_t merged_vertices = 0;  ///< vertices that coincided exactly with an earlier one
};

/// Merges vertices whose coordinates are bit-for-bit equal (no tolerance: a tolerance would
/// close real gaps and hide them from an audit). Faces are kept, even if they become degenerate.
WeldResult weld_coincident_vertices(const Mesh& mesh);

/// Signed volume enclosed by a closed mesh, m^3 (positive when outward oriented): the sum of
/// signed tetrahedra (p0 - o) . ((p1 - o) x (p2 - o)) / 6 with o the first vertex, which keeps
/// the terms small; the determinants are accumulated with Neumaier's compensated sum and
/// divided by 6 once. Meaningful for closed meshes only. Error for a mesh with no faces.
double signed_volume_m3(const Mesh& mesh);

/// Centroid of the solid a closed, outward mesh bounds (uniform density): the signed
/// tetrahedra from the first vertex, each weighing its volume at its own centroid. Empty when
/// the mesh has no faces or its tetrahedra sum to no positive volume (open, inward or flat).
std::optional<Vec3> solid_centroid(const Mesh& mesh);

}  // namespace fruitmesh
