// Every use of CGAL's Polygon Mesh Processing in this module, in one translation unit
// (docs/architecture.md: CGAL-heavy code costs a minute of compile time per file).

#include "fruitmesh/volume/mesh_repair.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <array>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "face_cleanup.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/detail/remove_crossings.hpp"
#include "fruitmesh/detail/surface_mesh.hpp"

namespace fruitmesh {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using detail::Kernel;
using detail::Point;
using detail::SurfaceMesh;
using detail::to_mesh;
using Polygon = std::vector<std::size_t>;

/// A triangle soup in CGAL's terms, for orient_polygon_soup and polygon_soup_to_polygon_mesh.
struct Soup {
  std::vector<Point> points;
  std::vector<Polygon> polygons;
};

void check_indices(const Mesh& mesh, const char* what) {
  if (mesh.faces.empty()) throw Error(std::string(what) + ": the mesh has no faces");
  for (const Triangle& t : mesh.faces) {
    for (const std::uint32_t v : t) {
      if (v >= mesh.vertices.size()) {
        throw Error(std::string(what) + ": a face refers to a vertex the mesh does not have");
      }
    }
  }
}

bool repeats_vertex(const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }

/// The soup of the given faces, over the vertices they use only.
Soup make_soup(const Mesh& mesh, const std::vector<Triangle>& faces) {
  Soup soup;
  std::vector<std::size_t> index(mesh.vertices.size(), SIZE_MAX);
  soup.polygons.reserve(faces.size());
  for (const Triangle& t : faces) {
    Polygon polygon(3);
    for (int k = 0; k < 3; ++k) {
      std::size_t& i = index[t[k]];
      if (i == SIZE_MAX) {
        i = soup.points.size();
        const Vec3& p = mesh.vertices[t[k]];
        soup.points.emplace_back(p.x(), p.y(), p.z());
      }
      polygon[k] = i;
    }
    soup.polygons.push_back(std::move(polygon));
  }
  return soup;
}

/// Orients the soup consistently (splitting non-manifold vertices) and builds the halfedge
/// mesh; returns how many points were duplicated to do so. Error when the soup still is no
/// polygon mesh, which orient_polygon_soup is meant to rule out (checked in release builds,
/// where CGAL's own precondition is compiled away).
std::size_t build_surface(Soup& soup, SurfaceMesh& surface, const char* what) {
  const std::size_t points_before = soup.points.size();
  PMP::orient_polygon_soup(soup.points, soup.polygons);
  if (!PMP::is_polygon_soup_a_polygon_mesh(soup.polygons)) {
    throw Error(std::string(what) + ": the faces cannot be made into a manifold surface");
  }
  PMP::polygon_soup_to_polygon_mesh(soup.points, soup.polygons, surface);
  return soup.points.size() - points_before;
}

/// One border halfedge of each boundary cycle of the surface, with the cycle's length.
std::vector<std::pair<SurfaceMesh::Halfedge_index, std::size_t>> border_cycles(
    const SurfaceMesh& surface) {
  std::vector<std::pair<SurfaceMesh::Halfedge_index, std::size_t>> cycles;
  std::vector<bool> visited(surface.number_of_halfedges(), false);
  for (const auto h : surface.halfedges()) {
    if (!surface.is_border(h) || visited[h.idx()]) continue;
    std::size_t length = 0;
    for (auto g = h; !visited[g.idx()]; g = surface.next(g)) {
      visited[g.idx()] = true;
      ++length;
    }
    cycles.emplace_back(h, length);
  }
  return cycles;
}

/// True when the corners of b, by position, run the same way round as those of a.
bool same_orientation(const Mesh& ma, const Triangle& a, const Mesh& mb, const Triangle& b) {
  for (int k = 0; k < 3; ++k) {
    if (mb.vertices[b[k]] == ma.vertices[a[0]]) {
      return mb.vertices[b[(k + 1) % 3]] == ma.vertices[a[1]];
    }
  }
  return true;  // not the same triangle; cannot happen for a soup built face by face
}

std::array<Point, 3> corners(const SurfaceMesh& surface, SurfaceMesh::Face_index f) {
  std::array<Point, 3> points;
  int k = 0;
  for (const auto v : CGAL::vertices_around_face(surface.halfedge(f), surface)) {
    if (k < 3) points[k++] = surface.point(v);
  }
  return points;
}

/// Whether two triangles that CGAL reports as intersecting cross other than at corners they
/// share by position. Splitting a non-manifold vertex leaves faces meeting through two copies
/// of one point, which CGAL cannot tell from a crossing. With one shared corner p the
/// intersection is a segment from p, and it leaves p exactly when an edge opposite p meets
/// the other triangle; with a shared edge the triangles overlap only when coplanar on one side.
bool faces_cross(const std::array<Point, 3>& a, const std::array<Point, 3>& b) {
  std::vector<int> shared_a, alone_a, alone_b;
  for (int i = 0; i < 3; ++i) {
    (std::find(b.begin(), b.end(), a[i]) != b.end() ? shared_a : alone_a).push_back(i);
    if (std::find(a.begin(), a.end(), b[i]) == a.end()) alone_b.push_back(i);
  }
  if (shared_a.empty()) return true;
  if (shared_a.size() == 3) return true;  // the same triangle twice
  const Kernel::Triangle_3 ta(a[0], a[1], a[2]), tb(b[0], b[1], b[2]);
  if (shared_a.size() == 1) {
    return CGAL::do_intersect(Kernel::Segment_3(a[alone_a[0]], a[alone_a[1]]), tb) ||
           CGAL::do_intersect(Kernel::Segment_3(b[alone_b[0]], b[alone_b[1]]), ta);
  }
  const Point& p = a[shared_a[0]];
  const Point& q = a[shared_a[1]];
  const Point& r = a[alone_a[0]];
  const Point& s = b[alone_b[0]];
  return CGAL::coplanar(p, q, r, s) && !CGAL::collinear(p, q, r) &&
         CGAL::coplanar_orientation(p, q, r, s) == CGAL::POSITIVE;
}

/// The pairs of faces of `mesh` that cross by self_intersects()'s definition, as indices into
/// mesh.faces (a face of zero area paired with itself). The one test behind the audit's
/// `self_intersecting` and the repair's `self_intersections_left`, so that the two cannot
/// disagree about a surface.
std::vector<std::pair<std::size_t, std::size_t>> crossing_faces(const Mesh& mesh) {
  // Vertices are identified by position: welded first, so that a face whose corners repeat a
  // position (one that collapses to a segment or a point) is left out like one repeating an
  // index, before it can be taken for a copy of another collapsed face.
  const WeldResult welded = weld_coincident_vertices(mesh);
  std::vector<std::pair<std::size_t, std::size_t>> crossing;
  std::vector<Triangle> faces;
  std::vector<std::size_t> original;         // faces[i] is mesh.faces[original[i]]
  std::map<Triangle, std::size_t> first_on;  // sorted vertices -> the first face on them
  for (std::size_t i = 0; i < welded.mesh.faces.size(); ++i) {
    const Triangle& t = welded.mesh.faces[i];
    if (repeats_vertex(t)) continue;
    Triangle key = t;
    std::sort(key.begin(), key.end());
    // Two faces on the same three points overlap entirely (and would not make one surface).
    const auto [first, inserted] = first_on.try_emplace(key, i);
    if (!inserted) {
      crossing.emplace_back(first->second, i);
      continue;
    }
    faces.push_back(t);
    original.push_back(i);
  }
  if (faces.empty()) return crossing;
  Soup soup = make_soup(welded.mesh, faces);
  SurfaceMesh surface;
  build_surface(soup, surface, "self-intersection test");
  std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
  PMP::self_intersections(surface, std::back_inserter(pairs));
  // Face i of the surface is polygon i of the soup (detail::to_mesh).
  for (const auto& [f, g] : pairs) {
    if (f == g || faces_cross(corners(surface, f), corners(surface, g))) {
      crossing.emplace_back(original[f.idx()], original[g.idx()]);
    }
  }
  return crossing;
}

std::string count_text(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace

bool self_intersects(const Mesh& mesh) {
  check_indices(mesh, "self-intersection test");
  return !crossing_faces(mesh).empty();
}

RepairResult repair_mesh(const Mesh& mesh, const RepairParams& params) {
  check_indices(mesh, "repair");
  RepairResult result;
  auto record = [&result](const char* kind, std::size_t count, std::string description) {
    if (count > 0) result.changes.push_back({kind, count, std::move(description)});
  };
  const MeshTopology input_topology = analyze_topology(mesh);

  const WeldResult welded = weld_coincident_vertices(mesh);
  record("weld", welded.merged_vertices,
         count_text(welded.merged_vertices, "vertex", "vertices") +
             " merged into an earlier vertex at the same position");

  const detail::FaceCleanup cleanup = detail::clean_faces(welded.mesh.faces, false);
  const std::vector<Triangle>& faces = cleanup.faces;
  record("degenerate_faces", cleanup.degenerate,
         count_text(cleanup.degenerate, "face", "faces") + " using one vertex twice dropped");
  record("cancelling_faces", cleanup.cancelling,
         count_text(cleanup.cancelling, "face", "faces") +
             " in pairs on the same vertices in opposite directions (zero-volume fins) dropped");
  record("duplicate_faces", cleanup.duplicate,
         count_text(cleanup.duplicate, "face", "faces") +
             " repeating an earlier face in the same direction dropped");
  if (faces.empty()) throw Error("repair: no face is left after dropping degenerate faces");

  Soup soup = make_soup(welded.mesh, faces);
  SurfaceMesh surface;
  const std::size_t split = build_surface(soup, surface, "repair");
  record("split_non_manifold_vertices", split,
         count_text(split, "vertex", "vertices") +
             " duplicated so that every vertex has one fan of faces");

  std::size_t filled = 0, patch_faces = 0;
  for (const auto& [h, length] : border_cycles(surface)) {
    if (length > params.max_hole_edges) continue;
    std::vector<SurfaceMesh::Face_index> patch;
    PMP::triangulate_hole(surface, h, std::back_inserter(patch));
    // A hole that has no patch without a non-manifold edge or a degenerate triangle (a cycle
    // through several copies of one split vertex) is left as it was.
    if (!surface.is_border(h)) {
      ++filled;
      patch_faces += patch.size();
    }
  }
  // What is left open, whether too large to fill or without a patch.
  result.holes_left = border_cycles(surface).size();
  record("holes_filled", filled,
         count_text(filled, "hole", "holes") + " of at most " +
             std::to_string(params.max_hole_edges) + " edges filled with " +
             count_text(patch_faces, "face", "faces"));

  // Outward: PMP's nesting-aware orientation needs a closed surface free of self-intersections;
  // otherwise a closed surface is turned inside out as a whole if its volume is negative.
  // (Orienting moves no point, so the crossings found here are still the crossings below.)
  // Crossings are the audit's (crossing_faces): CGAL's own test on the surface would take the
  // copies of a split pinch vertex for two points and two faces touching there for a crossing.
  std::vector<std::pair<std::size_t, std::size_t>> crossing;
  if (CGAL::is_closed(surface)) {
    crossing = crossing_faces(to_mesh(surface));
    if (crossing.empty()) {
      PMP::orient_to_bound_a_volume(surface);
    } else if (PMP::volume(surface) < 0) {
      PMP::reverse_face_orientations(surface);
    }
  }

  result.mesh = to_mesh(surface);
  std::size_t flipped = 0;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    if (!same_orientation(welded.mesh, faces[i], result.mesh, result.mesh.faces[i])) ++flipped;
  }
  record("faces_flipped", flipped,
         count_text(flipped, "face", "faces") +
             " reversed to agree with their neighbours and "
             "face outward");

  // Crossing faces last (the face correspondence above is lost once faces are replaced),
  // remeshed when CGAL's local repair leaves none, then oriented by nesting; else the surface
  // stays as it was and the crossings are reported as left.
  if (!crossing.empty()) {
    std::set<std::size_t> involved;
    for (const auto& [a, b] : crossing) involved.insert({a, b});
    if (detail::remove_crossings(surface)) {
      PMP::orient_to_bound_a_volume(surface);
      result.mesh = to_mesh(surface);
      record("self_intersections_removed", involved.size(),
             count_text(involved.size(), "crossing face", "crossing faces") +
                 " and their neighbourhood remeshed so that no two faces cross");
      // CGAL judged the remeshed surface by its own test; what is reported is the audit's.
      result.self_intersections_left = !crossing_faces(result.mesh).empty();
    } else {
      result.self_intersections_left = true;
    }
  }
  record("unreferenced_vertices", input_topology.unreferenced_vertices,
         count_text(input_topology.unreferenced_vertices, "vertex", "vertices") +
             " no face used dropped");
  return result;
}

}  // namespace fruitmesh
