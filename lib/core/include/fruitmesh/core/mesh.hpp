#pragma once
/// \file
/// Mesh: the one triangle-mesh type of the library (docs/architecture.md says why it is an
/// indexed face set): shared vertices in metres and triangles as vertex-index triples,
/// counter-clockwise seen from outside.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fruitmesh/core/types.hpp"

namespace fruitmesh {

using Triangle = std::array<std::uint32_t, 3>;  ///< vertex indices, counter-clockwise from outside

/// An indexed triangle mesh. It may hold any triangle soup (open, non-manifold, degenerate):
/// readers keep what the file says, and mesh_topology.hpp tells what it is.
struct Mesh {
  std::vector<Vec3> vertices;   ///< V positions, metres
  std::vector<Triangle> faces;  ///< F triangles

  std::size_t num_vertices() const { return vertices.size(); }
  std::size_t num_faces() const { return faces.size(); }
  bool empty() const { return faces.empty(); }
};

/// The mesh with every vertex mapped by T (a rigid or affine transform); the faces as they were.
inline Mesh transform_mesh(Mesh mesh, const Mat4& T) {
  for (Vec3& v : mesh.vertices) v = transform_point(T, v);
  return mesh;
}

/// Calls f(a, b, c) with each face's corners relative to `origin` (the first vertex keeps the
/// differences, and the products of the volume and moment sums, small far from the origin).
template <typename F>
void for_each_face_about(const Mesh& mesh, const Vec3& origin, F&& f) {
  for (const Triangle& t : mesh.faces) {
    f(mesh.vertices[t[0]] - origin, mesh.vertices[t[1]] - origin, mesh.vertices[t[2]] - origin);
  }
}

}  // namespace fruitmesh
