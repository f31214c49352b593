// The Delaunay-based strategies: CGAL's regularized alpha shape and advancing front surface
// reconstruction, each closed into a watertight Surface_mesh.

#include <CGAL/Advancing_front_surface_reconstruction.h>
#include <CGAL/Alpha_shape_3.h>
#include <CGAL/Alpha_shape_cell_base_3.h>
#include <CGAL/Alpha_shape_vertex_base_3.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/boost/graph/helpers.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "fruitmesh/detail/remove_crossings.hpp"
#include "fruitmesh/detail/surface_mesh.hpp"
#include "surface_backends.hpp"

namespace fruitmesh::detail {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;

using Polygon = std::array<std::size_t, 3>;

using AlphaVertex = CGAL::Alpha_shape_vertex_base_3<Kernel>;
using AlphaCell = CGAL::Alpha_shape_cell_base_3<Kernel>;
using AlphaTds = CGAL::Triangulation_data_structure_3<AlphaVertex, AlphaCell>;
using AlphaDelaunay = CGAL::Delaunay_triangulation_3<Kernel, AlphaTds, CGAL::Fast_location>;
using AlphaShape = CGAL::Alpha_shape_3<AlphaDelaunay>;

std::vector<Point> to_points(const std::vector<Vec3>& points) {
  std::vector<Point> out;
  out.reserve(points.size());
  for (const Vec3& p : points) out.emplace_back(p.x(), p.y(), p.z());
  return out;
}

/// A triangle soup into a Surface_mesh: orient_polygon_soup makes the orientation consistent
/// and splits non-manifold vertices and edges into separate copies, so the halfedge structure
/// accepts every triangle. Empty when the soup is empty.
SurfaceMesh soup_to_mesh(std::vector<Point> points, std::vector<Polygon> polygons) {
  SurfaceMesh surface;
  if (polygons.empty()) return surface;
  PMP::orient_polygon_soup(points, polygons);
  PMP::polygon_soup_to_polygon_mesh(points, polygons, surface);
  return surface;
}

/// The solid: the finite cells inside, by address.
using Solid = std::unordered_set<const void*>;

/// The boundary of a solid as triangles turned away from their solid cell; vertex i of
/// `points` is the triangulation's vertex `handles[i]`.
struct SolidBoundary {
  std::vector<Point> points;
  std::vector<AlphaShape::Vertex_handle> handles;
  std::vector<Polygon> faces;
};

SolidBoundary boundary_of(const AlphaShape& shape, const Solid& solid) {
  SolidBoundary boundary;
  std::unordered_map<const void*, std::size_t> index;
  for (auto c = shape.finite_cells_begin(); c != shape.finite_cells_end(); ++c) {
    if (solid.count(&*c) == 0) continue;
    for (int i = 0; i < 4; ++i) {
      if (solid.count(&*c->neighbor(i)) != 0) continue;
      Polygon face{};
      for (int j = 0; j < 3; ++j) {
        const auto v = c->vertex((i + 1 + j) % 4);
        const auto [it, inserted] = index.emplace(&*v, boundary.points.size());
        if (inserted) {
          boundary.points.push_back(v->point());
          boundary.handles.push_back(v);
        }
        face[j] = it->second;
      }
      // Cells are positively oriented, so the opposite vertex lies on the side the facet's
      // normal points to when orientation() is positive: turn it the other way, outward.
      if (CGAL::orientation(boundary.points[face[0]], boundary.points[face[1]],
                            boundary.points[face[2]], c->vertex(i)->point()) == CGAL::POSITIVE) {
        std::swap(face[1], face[2]);
      }
      boundary.faces.push_back(face);
    }
  }
  return boundary;
}

/// The outside is what a ball of radius sqrt(alpha) reaches from infinity: from the infinite
/// cells, through facets the alpha shape classifies as exterior (the ball passes them).
/// Exterior cells it cannot reach are voids behind the sampled surface (a scan samples the
/// skin, never the inside, so the big inner tetrahedra are exterior at any alpha below the
/// fruit's radius): they join the solid, so its boundary is the one outer shell.
void fill_cavities(const AlphaShape& shape, Solid& solid) {
  std::unordered_set<const void*> outside;
  std::vector<AlphaShape::Cell_handle> stack;
  for (auto c = shape.all_cells_begin(); c != shape.all_cells_end(); ++c) {
    if (shape.is_infinite(c)) {
      outside.insert(&*c);
      stack.push_back(c);
    }
  }
  while (!stack.empty()) {
    const AlphaShape::Cell_handle c = stack.back();
    stack.pop_back();
    for (int i = 0; i < 4; ++i) {
      const AlphaShape::Cell_handle n = c->neighbor(i);
      if (solid.count(&*n) != 0) continue;
      if (shape.classify(AlphaShape::Facet(c, i)) != AlphaShape::EXTERIOR) continue;
      if (outside.insert(&*n).second) stack.push_back(n);
    }
  }
  for (auto c = shape.finite_cells_begin(); c != shape.finite_cells_end(); ++c) {
    if (outside.count(&*c) == 0) solid.insert(&*c);
  }
}

/// Adds to the solid the finite exterior cells at the boundary's non-manifold edges (more
/// than two faces) and vertices (faces in more than one fan). False when there was none.
bool make_manifold_step(const AlphaShape& shape, const SolidBoundary& boundary, Solid& solid) {
  std::map<std::pair<std::size_t, std::size_t>, int> edge_faces;
  std::vector<std::vector<std::size_t>> vertex_faces(boundary.points.size());
  for (std::size_t f = 0; f < boundary.faces.size(); ++f) {
    const Polygon& face = boundary.faces[f];
    for (int k = 0; k < 3; ++k) {
      const std::size_t a = face[k], b = face[(k + 1) % 3];
      ++edge_faces[{std::min(a, b), std::max(a, b)}];
      vertex_faces[a].push_back(f);
    }
  }
  std::vector<char> bad(boundary.points.size(), 0);
  for (const auto& [edge, count] : edge_faces) {
    if (count > 2) bad[edge.first] = bad[edge.second] = 1;
  }
  // A vertex's faces form one fan when they connect through their edges at the vertex.
  for (std::size_t v = 0; v < boundary.points.size(); ++v) {
    if (bad[v]) continue;
    const std::vector<std::size_t>& faces = vertex_faces[v];
    std::vector<std::size_t> parent(faces.size());
    for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = i;
    const auto root = [&](std::size_t i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    };
    std::map<std::size_t, std::size_t> first_face_with;  // other end of an edge at v -> face
    for (std::size_t i = 0; i < faces.size(); ++i) {
      for (const std::size_t w : boundary.faces[faces[i]]) {
        if (w == v) continue;
        const auto [it, inserted] = first_face_with.emplace(w, i);
        if (!inserted) parent[root(i)] = root(it->second);
      }
    }
    std::size_t fans = 0;
    for (std::size_t i = 0; i < faces.size(); ++i) fans += root(i) == i ? 1 : 0;
    if (fans > 1) bad[v] = 1;
  }
  bool changed = false;
  std::vector<AlphaShape::Cell_handle> cells;
  for (std::size_t v = 0; v < boundary.points.size(); ++v) {
    if (!bad[v]) continue;
    cells.clear();
    shape.finite_incident_cells(boundary.handles[v], std::back_inserter(cells));
    for (const AlphaShape::Cell_handle& c : cells) changed |= solid.insert(&*c).second;
  }
  return changed;
}

}  // namespace

BackendSurface alpha_shape_surface(const std::vector<Vec3>& points, double spacing_m,
                                   const SurfaceParams& params) {
  BackendSurface result;
  const std::vector<Point> cgal_points = to_points(points);
  AlphaShape shape(cgal_points.begin(), cgal_points.end(), 0, AlphaShape::REGULARIZED);
  if (shape.dimension() < 3) {
    result.failure = "alpha shape: the points span no volume (coplanar or collinear)";
    return result;
  }
  // The rule: the larger of a fixed number of spacings (bridges the gaps between scan rows)
  // and the smallest alpha whose shape is one solid component holding every point; then
  // doubled while the ball still gets inside through a larger gap (the grazing band a mirror
  // completion leaves open), which shows as the points' centroid lying outside the solid:
  // a fruit is star-shaped about its centroid.
  const double floor_radius = params.alpha_radius_spacings * spacing_m;
  double alpha = floor_radius * floor_radius;  // CGAL's alpha is a squared radius
  const auto optimal = shape.find_optimal_alpha(1);
  if (optimal != shape.alpha_end()) alpha = std::max(alpha, *optimal);
  Point centroid(0, 0, 0);
  {
    Vec3 sum = Vec3::Zero();
    for (const Vec3& p : points) sum += p;
    sum /= static_cast<double>(points.size());
    centroid = Point(sum.x(), sum.y(), sum.z());
  }
  const AlphaShape::Cell_handle centre_cell = shape.locate(centroid);
  Solid solid;
  for (int doubling = 0; doubling <= params.alpha_max_doublings; ++doubling) {
    if (doubling > 0) alpha *= 4;  // radius doubled
    shape.set_alpha(alpha);
    solid.clear();
    for (auto c = shape.finite_cells_begin(); c != shape.finite_cells_end(); ++c) {
      if (shape.classify(c) == AlphaShape::INTERIOR) solid.insert(&*c);
    }
    if (solid.empty()) continue;
    fill_cavities(shape, solid);
    if (solid.count(&*centre_cell) != 0) break;
  }
  result.scale_m = std::sqrt(alpha);
  if (solid.empty()) {
    result.failure = "alpha shape: no solid component at alpha radius " +
                     std::to_string(result.scale_m * 1e3) + " mm";
    return result;
  }
  if (solid.count(&*centre_cell) == 0) {
    result.failure =
        "alpha shape: the points' centroid stays outside the solid up to alpha "
        "radius " +
        std::to_string(result.scale_m * 1e3) + " mm";
    return result;
  }
  // Where two parts of the solid touch along an edge or at a vertex, its boundary is not a
  // manifold: the exterior cells there join the solid (a sliver's worth of volume each),
  // until the boundary is one; at worst this ends at the convex hull, which is one.
  constexpr int kMaxRepairPasses = 100;
  for (int pass = 0; pass < kMaxRepairPasses; ++pass) {
    const SolidBoundary boundary = boundary_of(shape, solid);
    if (!make_manifold_step(shape, boundary, solid)) {
      for (const Point& p : boundary.points) result.mesh.vertices.emplace_back(p.x(), p.y(), p.z());
      for (const Polygon& f : boundary.faces) {
        result.mesh.faces.push_back({static_cast<std::uint32_t>(f[0]),
                                     static_cast<std::uint32_t>(f[1]),
                                     static_cast<std::uint32_t>(f[2])});
      }
      return result;
    }
  }
  result.failure = "alpha shape: the boundary stayed non-manifold after " +
                   std::to_string(kMaxRepairPasses) + " repair passes";
  return result;
}

BackendSurface advancing_front_surface(const std::vector<Vec3>& points,
                                       const SurfaceParams& params) {
  BackendSurface result;
  std::vector<Point> cgal_points = to_points(points);
  std::vector<Polygon> polygons;
  CGAL::advancing_front_surface_reconstruction(cgal_points.begin(), cgal_points.end(),
                                               std::back_inserter(polygons),
                                               params.afront_radius_ratio, params.afront_beta_rad);
  SurfaceMesh surface = soup_to_mesh(std::move(cgal_points), std::move(polygons));
  if (surface.is_empty()) {
    result.failure = "advancing front: no surface (coplanar, collinear or too few points)";
    return result;
  }
  // Stray patches (a few triangles across a gap) would each need their own closure.
  PMP::keep_largest_connected_components(surface, 1);
  surface.collect_garbage();
  // Close every hole with a triangulation refined to the surrounding density and faired
  // (Liepa 2003), so the patch continues the surface's curvature instead of lying flat.
  std::vector<SurfaceMesh::Halfedge_index> borders;
  PMP::extract_boundary_cycles(surface, std::back_inserter(borders));
  for (const auto h : borders) {
    std::vector<SurfaceMesh::Face_index> patch_faces;
    std::vector<SurfaceMesh::Vertex_index> patch_vertices;
    PMP::triangulate_refine_and_fair_hole(surface, h, std::back_inserter(patch_faces),
                                          std::back_inserter(patch_vertices));
  }
  if (!CGAL::is_closed(surface)) {
    result.failure = "advancing front: hole filling left the surface open";
    return result;
  }
  // The front folds over itself where it meets itself at an angle, and TetGen refuses a
  // surface that crosses itself (docs/results.md, "Measured choices in the code"): CGAL's
  // local remeshing of the crossing faces, kept only when it leaves none and the surface closed.
  if (PMP::does_self_intersect(surface)) remove_crossings(surface);
  // One closed component: the sign of its volume says which way it faces.
  if (PMP::volume(surface) < 0) PMP::reverse_face_orientations(surface);
  result.mesh = to_mesh(surface);
  return result;
}

}  // namespace fruitmesh::detail
