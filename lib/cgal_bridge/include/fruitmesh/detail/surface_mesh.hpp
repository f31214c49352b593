#pragma once
// The one conversion point between fruitmesh::Mesh and CGAL::Surface_mesh (docs/
// architecture.md): every CGAL algorithm of the modules that use CGAL (reconstruct, volume)
// reads and writes Surface_mesh, and only this header turns it into the library's mesh type.
// Header-only and private to those modules (target fruitmesh::cgal_bridge): CGAL stays out of
// every public header.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <vector>

#include "fruitmesh/core/mesh.hpp"

namespace fruitmesh::detail {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;

/// Vertices renumbered densely in Surface_mesh order; faces as their halfedge cycles, in face
/// index order (so face i of a mesh built from a polygon soup is polygon i).
inline Mesh to_mesh(const SurfaceMesh& surface) {
  Mesh mesh;
  // num_vertices() counts removed vertices too: every index a vertex can have.
  std::vector<std::uint32_t> index(surface.num_vertices());
  mesh.vertices.reserve(surface.number_of_vertices());
  for (const auto v : surface.vertices()) {
    index[v.idx()] = static_cast<std::uint32_t>(mesh.vertices.size());
    const Point& p = surface.point(v);
    mesh.vertices.emplace_back(p.x(), p.y(), p.z());
  }
  mesh.faces.reserve(surface.number_of_faces());
  for (const auto f : surface.faces()) {
    Triangle t{};
    int k = 0;
    for (const auto v : CGAL::vertices_around_face(surface.halfedge(f), surface)) {
      if (k < 3) t[k] = index[v.idx()];
      ++k;
    }
    if (k == 3) mesh.faces.push_back(t);
  }
  return mesh;
}

}  // namespace fruitmesh::detail
