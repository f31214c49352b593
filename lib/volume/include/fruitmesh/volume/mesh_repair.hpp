#pragma once
/// \file
/// Self-intersection test and mesh repair with CGAL's Polygon Mesh Processing.

#include <cstddef>
#include <string>
#include <vector>

#include "fruitmesh/core/mesh.hpp"

namespace fruitmesh {

/// True when two faces of the mesh cross (CGAL::Polygon_mesh_processing::does_self_intersect),
/// vertices being identified by position: faces that then repeat a vertex are left out, and
/// faces that meet only at corners they share by position do not cross (a pinched,
/// non-manifold vertex or edge is no crossing). Two faces on the same three positions, and a
/// face of zero area, count as self-intersecting.
bool self_intersects(const Mesh& mesh);

struct RepairParams {
  /// Holes with at most this many boundary edges are filled (CGAL triangulate_hole). 64 closes
  /// the pin-holes and slits of scans and exports without papering over a cut-off fruit end,
  /// whose rim has hundreds of edges on a 16k-face mesh.
  std::size_t max_hole_edges = 64;
};

/// One kind of change, how often it was made, and what it means.
struct RepairChange {
  /// "weld", "degenerate_faces", "cancelling_faces", "duplicate_faces",
  /// "split_non_manifold_vertices", "holes_filled", "faces_flipped", "unreferenced_vertices",
  /// "self_intersections_removed"
  std::string kind;
  std::size_t count = 0;    ///< vertices, faces or holes concerned
  std::string description;  ///< one line for people
};

struct RepairResult {
  Mesh mesh;                          ///< the repaired mesh
  std::vector<RepairChange> changes;  ///< only kinds with a non-zero count, in repair order
  /// boundary cycles of the result: holes larger than params.max_hole_edges, and holes
  /// triangulate_hole finds no patch for (every patch would add a non-manifold edge or a
  /// degenerate triangle)
  std::size_t holes_left = 0;
  /// faces of a closed result still cross (by self_intersects(), as the audit of the result
  /// would say) after CGAL's local repair
  bool self_intersections_left = false;
};

/// Repairs in this order: weld vertices at bit-identical positions; drop faces that repeat a
/// vertex (degenerate), pairs of faces on the same vertices in opposite directions (zero-volume
/// fins) and same-direction copies of a face; split non-manifold vertices and orient
/// faces consistently (CGAL orient_polygon_soup); fill holes up to max_hole_edges; when the
/// result is closed, orient every component to bound a volume (orient_to_bound_a_volume);
/// drop vertices no face uses; and when a closed result still has crossing faces, remesh them
/// locally (CGAL's experimental remove_self_intersections) and orient again. Error for a mesh
/// with no faces or a face index out of range.
RepairResult repair_mesh(const Mesh& mesh, const RepairParams& params = {});

}  // namespace fruitmesh
