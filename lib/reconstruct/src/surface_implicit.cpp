// The strategies that mesh an implicit surface: CGAL's alpha wrap (the boundary of the
// offset, alpha-carved union of the points) and Poisson surface reconstruction.

#include <CGAL/Eigen_solver_traits.h>
#include <CGAL/IO/facets_in_complex_2_to_triangle_mesh.h>
#include <CGAL/Implicit_surface_3.h>
#include <CGAL/Poisson_reconstruction_function.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Random.h>
#include <CGAL/Surface_mesh_default_criteria_3.h>
#include <CGAL/Surface_mesh_default_triangulation_3.h>
#include <CGAL/Surface_mesher_generator.h>
#include <CGAL/alpha_wrap_3.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/jet_estimate_normals.h>
#include <CGAL/property_map.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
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

// CGAL::poisson_surface_reconstruction_delaunay (CGAL 5.5's poisson_surface_reconstruction.h)
// taken apart into its documented steps, so that each can fail with a reason instead of
// printing or running away: the implicit function, a check of it, then the surface mesher.
using PoissonFunction = CGAL::Poisson_reconstruction_function<Kernel>;
using MesherTriangulation =
    CGAL::Surface_mesher::Surface_mesh_default_triangulation_3_generator<Kernel>::Type;
using Complex = CGAL::Surface_mesh_complex_2_in_triangulation_3<MesherTriangulation>;
using ImplicitSurface = CGAL::Implicit_surface_3<Kernel>;
using MesherTraits = CGAL::Surface_mesh_traits_generator_3<ImplicitSurface>::type;
using MesherCriteria = CGAL::Surface_mesh_default_criteria_3<MesherTriangulation>;
using Mesher =
    CGAL::Surface_mesher_generator<Complex, MesherTraits, MesherCriteria, CGAL::Manifold_tag>::type;
using ConjugateGradient =
    Eigen::ConjugateGradient<CGAL::Eigen_sparse_symmetric_matrix<double>::EigenType>;

/// CGAL's default Poisson solver (Eigen's conjugate gradient) that records whether it
/// converged instead of reporting it: compute_implicit_function prints "Error: cannot solve
/// Poisson equation" to std::cerr when the solver returns false, and lib/ never prints. The
/// function then goes on contouring an unsolved system, whose result poisson_surface drops.
/// Copies share the flag (compute_implicit_function takes the solver by value).
class RecordingSolver : public CGAL::Eigen_solver_traits<ConjugateGradient> {
 public:
  bool linear_solver(const Matrix& A, const Vector& B, Vector& X, NT& D) {
    *converged_ = Eigen_solver_traits::linear_solver(A, B, X, D);
    return true;
  }
  bool converged() const { return *converged_; }

 private:
  std::shared_ptr<bool> converged_ = std::make_shared<bool>(false);
};

/// True when the points are not all on one plane (exact predicates). CGAL's Poisson function
/// assumes a 3D Delaunay triangulation: on coplanar points solve_poisson crashes.
bool spans_space(const std::vector<PointNormal>& samples) {
  const Point& a = samples.front().first;
  const auto b = std::find_if(samples.begin(), samples.end(),
                              [&](const PointNormal& s) { return s.first != a; });
  if (b == samples.end()) return false;
  const auto c = std::find_if(b, samples.end(), [&](const PointNormal& s) {
    return !CGAL::collinear(a, b->first, s.first);
  });
  if (c == samples.end()) return false;
  return std::any_of(c, samples.end(), [&](const PointNormal& s) {
    return !CGAL::coplanar(a, b->first, c->first, s.first);
  });
}

/// CGAL's Poisson function inside its triangulation and +1 outside it. Outside the convex hull
/// of its Delaunay triangulation, Poisson_reconstruction_function::operator() returns the
/// value at one hull vertex of whichever infinite cell the point location walk ends in, which
/// depends on the previous query (docs/strategies.md counts how often): f is then
/// neither continuous nor a function of the point.
/// When some hull vertex is negative (the inside of an open scan leaks to the domain's edge),
/// the sign outside the hull flickers from query to query and the mesher, asked for facets
/// within a fraction of a spacing of {f = 0}, refines that noise without end: it ran out of
/// memory at 24 GB on one view (docs/strategies.md). Positive outside (CGAL's own convention:
/// set_contouring_value makes the hull positive by majority), {f < 0} lies inside the hull,
/// which CGAL's refinement keeps within 1.5 bounding radii of the points' centre: inside the
/// mesher's ball of 5 radii about the inner point, as Implicit_surface_3 requires. A leak is
/// then closed by hull facets, far from the fruit; close_and_orient keeps the largest part.
/// special_func is the one-walk evaluation CGAL's Poisson_implicit_surface_oracle_3 uses.
class InsideTheHull {
 public:
  explicit InsideTheHull(const PoissonFunction& function) : function_(&function) {}
  Kernel::FT operator()(const Point& p) const {
    const auto value = function_->special_func(p);
    return boost::get<2>(value) ? Kernel::FT(1) : boost::get<0>(value);
  }
  /// Whether p lies outside the triangulation, where the function is CGAL's no longer.
  bool outside(const Point& p) const { return boost::get<2>(function_->special_func(p)); }

 private:
  const PoissonFunction* function_;
};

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
  if (!spans_space(samples)) {
    result.failure = "poisson: the points lie on one plane";
    return result;
  }
  // The surface mesher's start points (Random_points_on_sphere_3 and _in_sphere_3 in
  // construct_initial_points) draw from CGAL's thread-local default generator, which is
  // clock-seeded: reseed it for reproducible output.
  CGAL::get_default_random() = CGAL::Random(params.poisson_seed);
  PoissonFunction function(samples.begin(), samples.end(),
                           CGAL::First_of_pair_property_map<PointNormal>(),
                           CGAL::Second_of_pair_property_map<PointNormal>());
  RecordingSolver solver;
  function.compute_implicit_function(solver, false);
  if (!solver.converged()) {
    result.failure = "poisson: the conjugate gradient did not converge on the Poisson equation";
    return result;
  }
  // Implicit_surface_3's precondition: the function is negative at its ball's centre. The
  // inner point is the triangulation vertex of least value, and the median over the input
  // points is 0 after contouring, so this fails only for a function without an inside.
  const Point inner = function.get_inner_point();
  const InsideTheHull bounded(function);
  if (!(bounded(inner) < 0)) {
    result.failure = "poisson: the implicit function has no inside";
    return result;
  }
  // poisson_surface_reconstruction_delaunay's mesher set-up, unchanged: a ball of 5 bounding
  // radii about the inner point, bisection to a thousandth of the distance bound.
  const double radius = std::sqrt(CGAL::to_double(function.bounding_sphere().squared_radius()));
  const double ball_radius = 5.0 * radius;
  const double bisection_error = params.poisson_distance_spacings * spacing_m / 1000.0;
  const ImplicitSurface implicit(bounded, Kernel::Sphere_3(inner, ball_radius * ball_radius),
                                 bisection_error / ball_radius);
  const MesherCriteria criteria(params.poisson_angle_deg,
                                params.poisson_radius_spacings * spacing_m,
                                params.poisson_distance_spacings * spacing_m);
  MesherTriangulation triangulation;
  Complex complex(triangulation);
  const MesherTraits traits;
  constexpr int kInitialPoints = 20;  // make_surface_mesh's default
  traits.construct_initial_points_object()(implicit, CGAL::inserter(triangulation), kInitialPoints);
  Mesher mesher(complex, implicit, traits, criteria);
  // make_surface_mesh's refine_mesh, one refinement step at a time, under the vertex cap.
  const double cap = params.poisson_max_vertices_per_point * static_cast<double>(n);
  CGAL::Null_mesh_visitor visitor;
  mesher.init();
  while (!mesher.is_algorithm_done()) {
    if (static_cast<double>(triangulation.number_of_vertices()) > cap) {
      char text[160];
      std::snprintf(text, sizeof text,
                    "poisson: the surface mesher passed %.0f vertices (%g per point) without "
                    "meeting its criteria",
                    cap, params.poisson_max_vertices_per_point);
      result.failure = text;
      return result;
    }
    mesher.one_step(visitor);
  }
  if (triangulation.number_of_vertices() == 0) {
    result.failure = "poisson: the mesher found no surface";
    return result;
  }
  SurfaceMesh surface;
  CGAL::facets_in_complex_2_to_triangle_mesh(complex, surface);
  result.failure = close_and_orient(surface, "poisson");
  if (!result.failure.empty()) return result;
  // Bisection leaves the vertices of a surface closed by the jump at the hull on either side
  // of it: one outside means the kept part is the leak, not a surface the points enclose.
  for (const auto v : surface.vertices()) {
    if (bounded.outside(surface.point(v))) {
      result.failure =
          "poisson: the implicit function's inside reaches the edge of its domain (the points "
          "enclose no volume)";
      return result;
    }
  }
  result.mesh = to_mesh(surface);
  return result;
}

}  // namespace fruitmesh::detail
