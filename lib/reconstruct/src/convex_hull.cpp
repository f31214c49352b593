// Exact convex hull. CGAL's Epick kernel evaluates every orientation predicate exactly
// (filtered, with an exact fallback), so the combinatorial hull is right even for nearly
// coplanar points; the output vertices are input points, so no construction rounds.

#include "fruitmesh/reconstruct/convex_hull.hpp"

#include <CGAL/Convex_hull_traits_3.h>
#include <CGAL/convex_hull_3.h>
#include <CGAL/version.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/core/voxel.hpp"
#include "fruitmesh/detail/surface_mesh.hpp"

// Two speed-ups below reach into CGAL::Convex_hull_3::internal, which CGAL may change in any
// release without a word: they are compiled only for the release series they were read in
// (5.5); any other CGAL, or FRUITMESH_CGAL_PUBLIC_ONLY (scripts/cgal_public_api.sh), gets
// quickhull through the public API alone, with the same exact predicates: the same hulls,
// more slowly (docs/results.md, "Measured choices in the code").
#if CGAL_VERSION_NR >= 1050500000 && CGAL_VERSION_NR < 1050600000 && \
    !defined(FRUITMESH_CGAL_PUBLIC_ONLY)
#define FRUITMESH_HULL_CGAL_INTERNALS 1
#else
#define FRUITMESH_HULL_CGAL_INTERNALS 0
#endif

namespace fruitmesh::hull_traits {

using detail::Point;

// The traits CGAL picks for a Surface_mesh output: exact orientation tests against the three
// points of each facet (Tag_true), never against a rounded plane.
using Exact = CGAL::Convex_hull_traits_3<detail::Kernel, CGAL::Default, CGAL::Tag_true>;

#if FRUITMESH_HULL_CGAL_INTERNALS
// CGAL's semi-static error bound for the sign of a 3x3 determinant of differences of doubles,
// evaluated as CGAL::determinant does (Static_filters/Orientation_3.h), doubled: quickhull
// runs its predicates with the FPU rounding upward (interval arithmetic's protector), where an
// operation errs by up to one ulp instead of half.
constexpr double kDeterminantErrorBound = 2 * 5.1107127829973299e-15;
// The bound's own range, as CGAL guards it: below, its product may underflow; above, the
// determinant may overflow.
constexpr double kMinFilteredMagnitude = 1e-97;
constexpr double kMaxFilteredMagnitude = 1e102;

// Quickhull picks each facet's farthest outside point with Less_signed_distance_to_plane_3,
// which the exact traits take from the kernel: interval arithmetic on every call, with a
// change of FPU mode each time, a sixth of the hull's time. This is the same predicate with a
// static filter in front, as CGAL has for the orientation test: the sign of
// det[q - p, r - p, a - b] for the facet (p, q, r), certain when it exceeds the bound, and
// the kernel's predicate otherwise, so every answer is the exact one.
class LessSignedDistanceToPlane {
 public:
  bool operator()(const Exact::Plane_3& h, const Point& a, const Point& b) const {
    const Point &p = h.p(), &q = h.q(), &r = h.r();
    const double qx = q.x() - p.x(), qy = q.y() - p.y(), qz = q.z() - p.z();
    const double rx = r.x() - p.x(), ry = r.y() - p.y(), rz = r.z() - p.z();
    const double dx = a.x() - b.x(), dy = a.y() - b.y(), dz = a.z() - b.z();
    const double max_x = std::max({std::abs(qx), std::abs(rx), std::abs(dx)});
    const double max_y = std::max({std::abs(qy), std::abs(ry), std::abs(dy)});
    const double max_z = std::max({std::abs(qz), std::abs(rz), std::abs(dz)});
    const double lowest = std::min({max_x, max_y, max_z});
    const double highest = std::max({max_x, max_y, max_z});
    if (lowest == 0) return false;  // a zero column: the determinant is exactly 0, not less
    if (lowest >= kMinFilteredMagnitude && highest < kMaxFilteredMagnitude) {
      const double det = CGAL::determinant(qx, qy, qz, rx, ry, rz, dx, dy, dz);
      const double bound = kDeterminantErrorBound * max_x * max_y * max_z;
      if (det > bound) return false;
      if (det < -bound) return true;  // a signed distance below b's
    }
    return Exact().less_signed_distance_to_plane_3_object()(h, a, b);
  }
};

struct Traits : Exact {
  using Less_signed_distance_to_plane_3 = LessSignedDistanceToPlane;
  Less_signed_distance_to_plane_3 less_signed_distance_to_plane_3_object() const { return {}; }
};

#endif
}  // namespace fruitmesh::hull_traits

#if FRUITMESH_HULL_CGAL_INTERNALS
// CGAL chooses its statically filtered outside test by the exact traits' type alone; the
// derived traits get the same one (without this, the generic test against a rounded plane).
template <>
class CGAL::Convex_hull_3::internal::Is_on_positive_side_of_plane_3<fruitmesh::hull_traits::Traits,
                                                                    boost::false_type>
    : public CGAL::Convex_hull_3::internal::Is_on_positive_side_of_plane_3<
          fruitmesh::hull_traits::Exact, boost::true_type> {
 public:
  using Is_on_positive_side_of_plane_3<fruitmesh::hull_traits::Exact,
                                       boost::true_type>::Is_on_positive_side_of_plane_3;
};
#endif

namespace fruitmesh {
namespace {

using detail::Point;

#if FRUITMESH_HULL_CGAL_INTERNALS
/// CGAL's quickhull written straight into an indexed triangle set (vertices are input points).
/// CGAL 5.5.1's public overload for that output picks the kernel itself as traits, whose
/// rounded facet planes put points of a sphere cap centimetres outside (test
/// SphereCapContainsEveryPoint); the same output with exact traits is the wrapper that
/// overload uses, given these traits. It skips the Surface_mesh and its copy from quickhull's
/// triangulation through a hash map, a sixth of the hull's time on a 1,200-point fruit.
Mesh quickhull(const std::vector<Point>& input) {
  std::vector<Point> points;
  std::vector<std::array<std::uint32_t, 3>> faces;
  CGAL::Convex_hull_3::internal::Indexed_triangle_set<decltype(points), decltype(faces)> out(points,
                                                                                             faces);
  CGAL::convex_hull_3(input.begin(), input.end(), out, hull_traits::Traits());
  Mesh mesh;
  mesh.vertices.reserve(points.size());
  for (const Point& p : points) mesh.vertices.emplace_back(p.x(), p.y(), p.z());
  mesh.faces.reserve(faces.size());
  for (const auto& f : faces) mesh.faces.push_back({f[0], f[1], f[2]});
  return mesh;
}
#else  // FRUITMESH_HULL_CGAL_INTERNALS
/// CGAL's quickhull through its public API: a Surface_mesh with the exact traits.
Mesh quickhull(const std::vector<Point>& input) {
  detail::SurfaceMesh surface;
  CGAL::convex_hull_3(input.begin(), input.end(), surface, hull_traits::Exact());
  return detail::to_mesh(surface);
}
#endif

/// The 26 directions of a cube's faces, edges and corners: their extreme points span an
/// inner polytope that holds most of a convex blob's points.
std::vector<Vec3> cull_directions() {
  std::vector<Vec3> directions;
  for (int x = -1; x <= 1; ++x) {
    for (int y = -1; y <= 1; ++y) {
      for (int z = -1; z <= 1; ++z) {
        if (x != 0 || y != 0 || z != 0) directions.push_back(Vec3(x, y, z).normalized());
      }
    }
  }
  return directions;
}

/// Whether quickhull's output is the triangulated sphere of points that span a volume: closed
/// and consistently oriented by construction, with F = 2V - 4 faces (Euler's formula).
/// Coplanar points make a fan over their polygon instead (F = V - 2, and CGAL 5.5.1 numbers
/// its last faces past the vertices), collinear ones a segment without faces: neither bounds a
/// volume, and neither passes this count, so no index of theirs is ever read.
bool is_closed_hull(const Mesh& hull) {
  return hull.faces.size() >= 4 && hull.faces.size() + 4 == 2 * hull.vertices.size();
}

/// Indices of points that may be hull vertices. The inner polytope is the hull of the extreme
/// points along fixed directions, so it lies inside the true hull: a point strictly inside it
/// (by more than a margin far above the rounding of the facet planes) is no hull vertex. Points
/// near its boundary are kept, so the cull can only keep too many, never too few.
std::vector<std::size_t> hull_candidates(const std::vector<Vec3>& points) {
  static const std::vector<Vec3> directions = cull_directions();
  std::vector<std::size_t> extreme(directions.size(), 0);
  for (std::size_t d = 0; d < directions.size(); ++d) {
    double best = -HUGE_VAL;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double s = directions[d].dot(points[i]);
      if (s > best) {
        best = s;
        extreme[d] = i;
      }
    }
  }
  std::vector<Point> inner_points;
  for (std::size_t i : extreme)
    inner_points.emplace_back(points[i].x(), points[i].y(), points[i].z());
  const Mesh inner = quickhull(inner_points);

  std::vector<std::size_t> all(points.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  if (!is_closed_hull(inner)) return all;  // the extremes are coplanar: nothing to cull with

  // Outward facet planes n . p <= offset, with unit normals.
  double extent = 0;
  for (const Vec3& p : inner.vertices) extent = std::max(extent, p.cwiseAbs().maxCoeff());
  // Plane coefficients carry a relative rounding of a few 1e-16 of the coordinates' size;
  // 1e-9 of it is a margin no rounding reaches and no real interior point misses by much.
  const double margin = 1e-9 * std::max(extent, 1e-300);
  std::vector<std::pair<Vec3, double>> planes;
  for (const Triangle& f : inner.faces) {
    const Vec3& a = inner.vertices[f[0]];
    const Vec3 n = (inner.vertices[f[1]] - a).cross(inner.vertices[f[2]] - a);
    const double length = n.norm();
    if (!(length > 0)) continue;  // a sliver facet bounds nothing; skipping it keeps more points
    planes.emplace_back(n / length, n.dot(a) / length);
  }
  std::vector<std::size_t> candidates;
  for (std::size_t i = 0; i < points.size(); ++i) {
    bool inside = true;
    for (const auto& [normal, offset] : planes) {
      if (normal.dot(points[i]) > offset - margin) {
        inside = false;
        break;
      }
    }
    if (!inside) candidates.push_back(i);
  }
  return candidates;
}

}  // namespace

HullResult convex_hull(const std::vector<Vec3>& points, const HullParams& params) {
  if (points.size() < 4) {
    throw Error("convex hull needs at least 4 points, got " + std::to_string(points.size()));
  }
  for (const Vec3& p : points) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
      throw Error("convex hull input has a non-finite coordinate");
    }
  }
  if (!(params.thin_cell_m >= 0.0) || !std::isfinite(params.thin_cell_m)) {
    throw Error("convex hull: thin_cell_m must be finite and non-negative");
  }
  HullResult result;
  result.input_points = points.size();
  std::vector<Vec3> thinned;
  if (params.thin_cell_m > 0.0) {
    for (std::size_t i : voxel_thin(points, params.thin_cell_m, VoxelPick::kOutermost)) {
      thinned.push_back(points[i]);
    }
    // Too few cells to span a volume: fall back to every point rather than fail.
    if (thinned.size() < 4) thinned = points;
  }
  const std::vector<Vec3>& source = params.thin_cell_m > 0.0 ? thinned : points;
  result.thinned_points = source.size();

  std::vector<Point> input;
  if (params.cull_interior) {
    const std::vector<std::size_t> keep = hull_candidates(source);
    input.reserve(keep.size());
    for (std::size_t i : keep) input.emplace_back(source[i].x(), source[i].y(), source[i].z());
  } else {
    input.reserve(source.size());
    for (const Vec3& p : source) input.emplace_back(p.x(), p.y(), p.z());
  }
  result.candidate_points = input.size();

  result.mesh = quickhull(input);
  if (!is_closed_hull(result.mesh)) {
    throw Error("convex hull input spans no volume (coplanar or collinear points)");
  }
  result.watertight = true;  // the sphere above; the positive volume below: facing outward
  result.volume_m3 = signed_volume_m3(result.mesh);  // eq. (10), outward faces: positive
  if (!(result.volume_m3 > 0)) throw Error("convex hull input spans no volume (coplanar points)");
  return result;
}

}  // namespace fruitmesh
