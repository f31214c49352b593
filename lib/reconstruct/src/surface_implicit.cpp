// The strategies that mesh an implicit surface: CGAL's alpha wrap (the boundary of the
// offset, alpha-carved union of the points) and Poisson surface reconstruction.

#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Random.h>
#include <CGAL/alpha_wrap_3.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/jet_estimate_normals.h>
#include <CGAL/poisson_surface_reconstruction.h>
#include <CGAL/property_map.h>

#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "fruitmesh/detail/surface_mesh.hpp"
#include "surface_backends.hpp"

namespace fruitmesh::detail {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;

using Vector = Kernel::Vector_3;
using PointNormal = std::pair<Point, Vector>;

/// Keeps the largest component and turns it outward (one closed component: the sign of its
/// volume says which way it faces); failure text when it is not closed.
std::string close_and_orient(SurfaceMesh& surface, const char* strategy) {
  if (surface.is_empty()) return std::string(strategy) + ": empty surface";
  PMP::keep_largest_connected_components(surface, 1);
  surface.collect_garbage();
  if (!CGAL::is_closed(surface)) return std::string(strategy) + ": the surface is not closed";
  if (PMP::volume(surface) < 0) PMP::reverse_face_orientations(surface);
  return {};
}

/// Winding number of a closed mesh about q: the faces' solid angles (Van Oosterom and
/// Strackee 1983) over 4 pi; +-1 inside, 0 outside.
double winding_number(const SurfaceMesh& surface, const Vec3& q) {
  double total = 0;
  for (const auto f : surface.faces()) {
    Vec3 corner[3];
    int k = 0;
    for (const auto v : CGAL::vertices_around_face(surface.halfedge(f), surface)) {
      const Point& p = surface.point(v);
      if (k < 3) corner[k] = Vec3(p.x(), p.y(), p.z()) - q;
      ++k;
    }
    const Vec3 &a = corner[0], &b = corner[1], &c = corner[2];
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double numerator = a.dot(b.cross(c));
    const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2.0 * std::atan2(numerator, denominator);
  }
  return total / (4.0 * std::numbers::pi);
}

/// One closed component of sphere topology (V - E + F = 2).
bool is_one_sphere(const SurfaceMesh& surface) {
  if (surface.is_empty() || !CGAL::is_closed(surface)) return false;
  std::vector<std::size_t> component(surface.number_of_faces() + surface.number_of_removed_faces());
  const std::size_t components =
      PMP::connected_components(surface, CGAL::make_property_map(component));
  const long euler = static_cast<long>(surface.number_of_vertices()) -
                     static_cast<long>(surface.number_of_edges()) +
                     static_cast<long>(surface.number_of_faces());
  return components == 1 && euler == 2;
}

/// Jet fitting (Cazals and Pouget 2005) on the observed points only, sequential so the
/// normals are bit-reproducible; each turned toward the camera, which saw the point from
/// outside. A mirror image's normal is its source's normal reflected by the same plane.
std::vector<PointNormal> oriented_jet_normals(const FruitPoints& input, std::size_t observed,
                                              std::size_t neighbours) {
  std::vector<PointNormal> samples;
  samples.reserve(input.points.size());
  for (std::size_t i = 0; i < observed; ++i) {
    const Vec3& p = input.points[i];
    samples.emplace_back(Point(p.x(), p.y(), p.z()), Vector(0, 0, 0));
  }
  CGAL::jet_estimate_normals<CGAL::Sequential_tag>(
      samples, static_cast<unsigned>(neighbours),
      CGAL::parameters::point_map(CGAL::First_of_pair_property_map<PointNormal>())
          .normal_map(CGAL::Second_of_pair_property_map<PointNormal>()));
  std::vector<Vec3> normals(observed);
  for (std::size_t i = 0; i < observed; ++i) {
    const Vector& v = samples[i].second;
    Vec3 normal(v.x(), v.y(), v.z());
    if (normal.dot(input.viewpoint - input.points[i]) < 0) normal = -normal;
    normals[i] = normal;
    samples[i].second = Vector(normal.x(), normal.y(), normal.z());
  }
  const Vec3& m = input.mirror_normal;
  for (std::size_t i = observed; i < input.points.size(); ++i) {
    const Vec3& p = input.points[i];
    const Vec3& source = normals[i - observed];
    const Vec3 reflected = source - 2.0 * source.dot(m) * m;
    samples.emplace_back(Point(p.x(), p.y(), p.z()),
                         Vector(reflected.x(), reflected.y(), reflected.z()));
  }
  return samples;
}

}  // namespace

BackendSurface alpha_wrap_surface(const std::vector<Vec3>& points, double spacing_m,
                                  const SurfaceParams& params) {
  BackendSurface result;
  std::vector<Point> cgal_points;
  cgal_points.reserve(points.size());
  for (const Vec3& p : points) cgal_points.emplace_back(p.x(), p.y(), p.z());
  const double offset = params.wrap_offset_spacings * spacing_m;
  // A ball smaller than a gap of the scan (the grazing band a mirror completion leaves open,
  // holes between rows) falls through it and wraps the shell from inside too: two shells, or
  // one with handles. The rule: start at wrap_alpha_spacings and double until the wrap is one
  // surface of sphere topology.
  // A ball that got in through a gap can also leave one surface of sphere topology, a cup
  // lining the inside: the points' centroid then lies outside it (a fruit is star-shaped
  // about its centroid), which is the second condition.
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  const auto wraps_fruit = [&](const SurfaceMesh& s) {
    return is_one_sphere(s) && std::abs(winding_number(s, centroid)) > 0.5;
  };
  SurfaceMesh surface;
  double alpha = params.wrap_alpha_spacings * spacing_m;
  bool found = false;
  for (int attempt = 0; attempt <= params.wrap_max_doublings && !found; ++attempt) {
    if (attempt > 0) alpha *= 2;
    surface.clear();
    CGAL::alpha_wrap_3(cgal_points, alpha, offset, surface);
    found = wraps_fruit(surface);
  }
  result.scale_m = alpha;
  if (!found) {
    result.failure =
        "alpha wrap: no single closed surface around the points' centroid up to "
        "alpha " +
        std::to_string(alpha * 1e3) + " mm";
    return result;
  }
  result.failure = close_and_orient(surface, "alpha wrap");
  if (result.failure.empty()) result.mesh = to_mesh(surface);
  return result;
}

BackendSurface poisson_surface(const FruitPoints& input, double spacing_m,
                               const SurfaceParams& params) {
  BackendSurface result;
  const std::size_t n = input.points.size();
  const std::size_t observed = input.observed == 0 ? n : input.observed;
  std::vector<PointNormal> samples;
  samples.reserve(n);
  if (!input.normals.empty()) {
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& p = input.points[i];
      const Vec3& v = input.normals[i];
      samples.emplace_back(Point(p.x(), p.y(), p.z()), Vector(v.x(), v.y(), v.z()));
    }
  } else {
    if (observed < params.poisson_jet_neighbors + 1) {
      result.failure = "poisson: " + std::to_string(observed) +
                       " observed points, fewer than the jet fit's neighbourhood";
      return result;
    }
    samples = oriented_jet_normals(input, observed, params.poisson_jet_neighbors);
  }
  // The surface mesher seeds its start points from CGAL's thread-local default generator,
  // which is clock-seeded: reseed it for reproducible output.
  CGAL::get_default_random() = CGAL::Random(params.poisson_seed);
  SurfaceMesh surface;
  const bool made = CGAL::poisson_surface_reconstruction_delaunay(
      samples.begin(), samples.end(), CGAL::First_of_pair_property_map<PointNormal>(),
      CGAL::Second_of_pair_property_map<PointNormal>(), surface, spacing_m,
      params.poisson_angle_deg, params.poisson_radius_spacings, params.poisson_distance_spacings,
      CGAL::Manifold_tag());
  if (!made) {
    result.failure = "poisson: the implicit function could not be solved";
    return result;
  }
  result.failure = close_and_orient(surface, "poisson");
  if (result.failure.empty()) result.mesh = to_mesh(surface);
  return result;
}

}  // namespace fruitmesh::detail
