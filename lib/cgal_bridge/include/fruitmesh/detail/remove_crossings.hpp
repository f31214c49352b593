#pragma once
// CGAL's local repair of crossing faces, shared by the advancing-front strategy and the mesh
// repair: kept in its own header because repair_self_intersections.h is heavy to compile and
// only those two translation units need it.

#include <CGAL/Polygon_mesh_processing/repair_self_intersections.h>

#include <utility>

#include "fruitmesh/detail/surface_mesh.hpp"

namespace fruitmesh::detail {

/// Tries CGAL's experimental remove_self_intersections (5.5: smoothing of the crossing faces'
/// neighbourhood, or its removal and a hole filling) on a copy of `surface`; the copy replaces
/// `surface` only when no crossing is left and it is still closed. True when it did.
inline bool remove_crossings(SurfaceMesh& surface) {
  SurfaceMesh attempt = surface;
  if (!CGAL::Polygon_mesh_processing::experimental::remove_self_intersections(attempt)) {
    return false;
  }
  attempt.collect_garbage();
  if (!CGAL::is_closed(attempt)) return false;
  surface = std::move(attempt);
  return true;
}

}  // namespace fruitmesh::detail
