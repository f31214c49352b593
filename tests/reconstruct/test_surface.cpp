// Every surface strategy against analytic truth: a sampled sphere (with its normals), a
// hemisphere completed by its mirror image, height fields of a box and a dome, and
// degenerate inputs that must fail with a reason, not crash.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/reconstruct/surface.hpp"
#include "fruitmesh/volume/mesh_repair.hpp"

namespace fruitmesh {
namespace {

constexpr double kRadius = 0.015;  // a strawberry-sized sphere, metres
const double kSphereVolume = 4.0 / 3.0 * std::numbers::pi * std::pow(kRadius, 3);

/// N points on a Fibonacci spiral over the sphere: near-uniform, deterministic.
std::vector<Vec3> fibonacci_sphere(std::size_t n, double radius) {
  std::vector<Vec3> points;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (static_cast<double>(i) + 0.5) / static_cast<double>(n);
    const double r = std::sqrt(1.0 - z * z);
    const double phi = golden * static_cast<double>(i);
    points.push_back(radius * Vec3(r * std::cos(phi), r * std::sin(phi), z));
  }
  return points;
}

/// The check every strategy's output must pass, whatever its volume.
void expect_closed_outward(const SurfaceResult& result) {
  ASSERT_TRUE(result.ok) << result.failure;
  EXPECT_TRUE(result.failure.empty());
  const MeshTopology topology = analyze_topology(result.mesh);
  EXPECT_TRUE(topology.closed);
  EXPECT_TRUE(topology.manifold);
  EXPECT_TRUE(topology.oriented);
  EXPECT_EQ(topology.components, 1u);
  EXPECT_TRUE(result.watertight);
  // Closed and oriented, a positive signed volume means the faces point outward.
  EXPECT_GT(signed_volume_m3(result.mesh), 0.0);
  EXPECT_DOUBLE_EQ(result.volume_m3, signed_volume_m3(result.mesh));
}

// 3000 points on a 15 mm sphere are 0.93 mm apart (median nearest neighbour, s). Each
// tolerance is the strategy's known bias at that spacing plus margin:
//  - hull, alpha, afront: polyhedra with their vertices on the sphere; a facet of edge ~1.1 s
//    lies a sagitta e^2 / (8 R) ~ 0.01 mm inside on average, -0.2% of volume; 1%.
//  - wrap: offset outward by 0.25 s = 0.23 mm (+4.6% of volume), its facets, chords about
//    alpha = 3 s long, sag back by alpha^2 / (8 R) = 0.06 mm (-1.3%): +2.5% measured; 1-5%.
//  - poisson: its mesher's facets are chords of the implicit sphere within 0.25 s of it:
//    -2.3% measured; 3.5%.
constexpr std::size_t kSpherePoints = 3000;
constexpr double kPolyhedronTolerance = 0.01;
constexpr double kPoissonTolerance = 0.035;
constexpr double kWrapBiasMin = 0.01;
constexpr double kWrapBiasMax = 0.05;

// A closed, outward mesh of the sphere's volume: within each strategy's tolerance, or for the
// wrap, outside by its offset.
void expect_sphere(SurfaceMethod method, const SurfaceResult& result) {
  expect_closed_outward(result);
  const double relative = result.volume_m3 / kSphereVolume - 1.0;
  if (method == SurfaceMethod::kWrap) {
    EXPECT_GT(relative, kWrapBiasMin);
    EXPECT_LT(relative, kWrapBiasMax);
  } else {
    const double tolerance =
        method == SurfaceMethod::kPoisson ? kPoissonTolerance : kPolyhedronTolerance;
    EXPECT_NEAR(relative, 0.0, tolerance) << surface_method_name(method);
  }
}

class SphereStrategy : public ::testing::TestWithParam<SurfaceMethod> {};

TEST_P(SphereStrategy, ClosedOutwardAndVolumeOfTheSphere) {
  FruitPoints input;
  input.points = fibonacci_sphere(kSpherePoints, kRadius);
  for (const Vec3& p : input.points) input.normals.push_back(p.normalized());
  const SurfaceResult result = reconstruct_surface(GetParam(), input);
  expect_sphere(GetParam(), result);
}

INSTANTIATE_TEST_SUITE_P(Strategies, SphereStrategy,
                         ::testing::Values(SurfaceMethod::kHull, SurfaceMethod::kAlpha,
                                           SurfaceMethod::kWrap, SurfaceMethod::kPoisson,
                                           SurfaceMethod::kAfront),
                         [](const auto& param_info) {
                           return surface_method_name(param_info.param);
                         });

/// The upper half (z < 0, toward a camera on the -z axis) of a Fibonacci sphere, then the
/// mirror images of those points in the plane z = 0, as mirror_complete lays them out.
FruitPoints mirrored_hemisphere() {
  FruitPoints input;
  for (const Vec3& p : fibonacci_sphere(kSpherePoints, kRadius)) {
    if (p.z() < 0) input.points.push_back(p);
  }
  input.observed = input.points.size();
  for (std::size_t i = 0; i < input.observed; ++i) {
    const Vec3 p = input.points[i];
    input.points.emplace_back(p.x(), p.y(), -p.z());
  }
  input.viewpoint = Vec3(0, 0, -0.35);  // the camera 35 cm above the centre
  input.mirror_normal = Vec3::UnitZ();
  input.table_normal = Vec3::UnitZ();
  input.table_offset_m = kRadius;
  return input;
}

class MirroredHemisphere : public ::testing::TestWithParam<SurfaceMethod> {};

// Poisson here fits its own normals (jet fitting, turned to the camera, reflected for the
// mirror images), so this also checks that orientation chain: a wrong sign would turn the
// implicit function inside out and the volume with it.
TEST_P(MirroredHemisphere, CompletesToTheSphere) {
  const SurfaceResult result = reconstruct_surface(GetParam(), mirrored_hemisphere());
  expect_sphere(GetParam(), result);
}

INSTANTIATE_TEST_SUITE_P(Strategies, MirroredHemisphere,
                         ::testing::Values(SurfaceMethod::kHull, SurfaceMethod::kAlpha,
                                           SurfaceMethod::kWrap, SurfaceMethod::kPoisson,
                                           SurfaceMethod::kAfront),
                         [](const auto& param_info) {
                           return surface_method_name(param_info.param);
                         });

TEST(Hull, IsTheHullItsParamsDescribe) {
  // The chain and a library user reach the one hull through reconstruct_surface: the default
  // thins to 2 mm cells, thin_cell_m 0 gives the exact hull of every point.
  FruitPoints input;
  input.points = fibonacci_sphere(kSpherePoints, kRadius);
  SurfaceParams exact;
  exact.hull = {.cull_interior = true, .thin_cell_m = 0.0};
  for (const SurfaceParams& params : {SurfaceParams{}, exact}) {
    const SurfaceResult result = reconstruct_surface(SurfaceMethod::kHull, input, params);
    const HullResult hull = convex_hull(input.points, params.hull);
    expect_closed_outward(result);
    EXPECT_EQ(result.mesh.num_faces(), hull.mesh.num_faces());
    EXPECT_NEAR(result.volume_m3, hull.volume_m3, 1e-12 * hull.volume_m3);
  }
  const SurfaceResult thinned = reconstruct_surface(SurfaceMethod::kHull, input);
  const SurfaceResult whole = reconstruct_surface(SurfaceMethod::kHull, input, exact);
  EXPECT_EQ(whole.mesh.num_vertices(), kSpherePoints);  // every point on a sphere is a vertex
  EXPECT_LT(thinned.mesh.num_vertices(), whole.mesh.num_vertices());
  EXPECT_LT(thinned.volume_m3, whole.volume_m3);
}

TEST(Poisson, SeededOutputIsReproducible) {
  const FruitPoints input = mirrored_hemisphere();
  const SurfaceResult a = reconstruct_surface(SurfaceMethod::kPoisson, input);
  const SurfaceResult b = reconstruct_surface(SurfaceMethod::kPoisson, input);
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_EQ(a.mesh.vertices, b.mesh.vertices);
  EXPECT_EQ(a.volume_m3, b.volume_m3);
}

// The mesher's vertex cap (SurfaceParams::poisson_max_vertices_per_point). At the default
// criteria the analytic sphere's mesh has 281 vertices, 0.09 per point; a cap of 0.05 per
// point (150 vertices) stops the mesher before it has closed the surface, which must come
// back as the cap's failure, with no mesh and nothing printed.
constexpr double kStarvingCap = 0.05;
const char* const kCapFailure = "poisson: the surface mesher passed ";

TEST(Poisson, VertexCapEndsTheMesherWithAFailure) {
  FruitPoints input;
  input.points = fibonacci_sphere(kSpherePoints, kRadius);
  for (const Vec3& p : input.points) input.normals.push_back(p.normalized());
  SurfaceParams params;
  params.poisson_max_vertices_per_point = kStarvingCap;
  ::testing::internal::CaptureStderr();
  const SurfaceResult result = reconstruct_surface(SurfaceMethod::kPoisson, input, params);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_FALSE(result.ok);
  EXPECT_EQ(result.failure.rfind(kCapFailure, 0), 0u) << result.failure;
  EXPECT_TRUE(result.mesh.faces.empty());
}

// A spacing a million times finer than the points' (1 nm against ~2 mm) asks the mesher for
// facets under 30 nm across (its radius bound, 30 spacings), over 10^12 vertices on the
// sphere: the default cap (10 per point, 5000 here) ends it in a fraction of a second
// instead of at the memory's end.
TEST(Poisson, TooFineASpacingStopsAtTheDefaultCap) {
  FruitPoints input;
  input.points = fibonacci_sphere(500, kRadius);
  for (const Vec3& p : input.points) input.normals.push_back(p.normalized());
  SurfaceParams params;
  params.spacing_m = 1e-9;
  const SurfaceResult result = reconstruct_surface(SurfaceMethod::kPoisson, input, params);
  EXPECT_FALSE(result.ok);
  EXPECT_EQ(result.failure.rfind(kCapFailure, 0), 0u) << result.failure;
}

// The failure that ran out of memory on the 420-view set: an implicit function whose inside
// reaches the convex hull of CGAL's triangulation, outside of which CGAL's function is not
// continuous. A saddle patch z = (x^2 - y^2) / R with its normals up encloses nothing: the
// function is negative below it out to 101 of the hull's 228 vertices (too few for CGAL to
// flip its sign), and CGAL's one-call poisson_surface_reconstruction_delaunay refined the
// jumps for over a minute, past 1.4 GB. Bounded by the hull, the mesher finishes; the surface
// it keeps runs out to the hull, and that is the failure, not the cap's.
TEST(Poisson, InsideReachingTheDomainEdgeFailsWithoutRunningAway) {
  constexpr int kHalfSteps = 30;
  constexpr double kStep = 0.5e-3;
  FruitPoints input;
  for (int i = -kHalfSteps; i <= kHalfSteps; ++i) {
    for (int j = -kHalfSteps; j <= kHalfSteps; ++j) {
      const double x = i * kStep, y = j * kStep;
      input.points.emplace_back(x, y, (x * x - y * y) / kRadius);
      input.normals.push_back(Vec3(-2 * x / kRadius, 2 * y / kRadius, 1).normalized());
    }
  }
  ::testing::internal::CaptureStderr();
  const SurfaceResult result = reconstruct_surface(SurfaceMethod::kPoisson, input);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.failure.find("reaches the edge of its domain"), std::string::npos)
      << result.failure;
}

// Height fields: points seen from above (-z) over a table at z = 0 (normal +z, the fruit
// frame's convention), on a jittered 0.5 mm lattice like a depth image's pixels.
constexpr double kPixel = 0.5e-3;

FruitPoints top_view(double half_width, const auto& height_at) {
  FruitPoints input;
  input.table_normal = Vec3::UnitZ();
  input.table_offset_m = 0.0;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.25 * kPixel, 0.25 * kPixel);
  const int steps = static_cast<int>(std::lround(2 * half_width / kPixel));
  for (int row = 0; row <= steps; ++row) {
    for (int column = 0; column <= steps; ++column) {
      const double px = -half_width + column * kPixel + jitter(rng);
      const double py = -half_width + row * kPixel + jitter(rng);
      const double h = height_at(px, py);
      if (h > 0) input.points.emplace_back(px, py, -h);
    }
  }
  return input;
}

// The box's footprint is the lattice's extent, 20 x 20 mm. The cells' outline, moved a
// quarter cell inward (no further, so that no cell's quad folds), lies on average a quarter
// cell outside the outermost points; those sit up to a quarter pixel inside the box edge, and
// the cell alignment adds +-half a cell per side, partly cancelling: measured +2.1% (about
// 0.1 mm per side). 3%.
constexpr double kBoxTolerance = 0.03;

TEST(Heightfield, BoxColumnVolume) {
  constexpr double kHalf = 10e-3, kHeight = 8e-3;
  const FruitPoints input = top_view(kHalf, [&](double x, double y) {
    return std::abs(x) <= kHalf && std::abs(y) <= kHalf ? kHeight : 0.0;
  });
  const SurfaceResult result = reconstruct_surface(SurfaceMethod::kHeightfield, input);
  expect_closed_outward(result);
  EXPECT_FALSE(self_intersects(result.mesh));
  const double truth = 4 * kHalf * kHalf * kHeight;
  EXPECT_NEAR(result.volume_m3 / truth - 1.0, 0.0, kBoxTolerance) << result.volume_m3 / truth;
}

// A dome (hemisphere standing on the table) is its own column volume, 2/3 pi r^3. Each cell
// takes its highest point, up to slope x cell above the cell's mean, partly undone by
// averaging four cells at each node; the rim's steep boundary cells, moved only a quarter
// cell inward, add to that. Measured +2.7%; 4%.
constexpr double kDomeTolerance = 0.04;

TEST(Heightfield, DomeColumnVolume) {
  const FruitPoints input = top_view(kRadius, [](double x, double y) {
    const double r2 = kRadius * kRadius - x * x - y * y;
    return r2 > 0 ? std::sqrt(r2) : 0.0;
  });
  const SurfaceResult result = reconstruct_surface(SurfaceMethod::kHeightfield, input);
  expect_closed_outward(result);
  // Curved boundaries are where half-cell moves folded cells over each other (37 of 42 views
  // of the synthetic set self-intersected); a quarter cell keeps every quad simple.
  EXPECT_FALSE(self_intersects(result.mesh));
  EXPECT_NEAR(result.volume_m3 / (kSphereVolume / 2) - 1.0, 0.0, kDomeTolerance);
}

TEST(Heightfield, StrayPointsAndHolesDoNotBreakTheMesh) {
  FruitPoints input = top_view(10e-3, [](double, double) { return 5e-3; });
  std::vector<Vec3> kept;
  for (std::size_t i = 0; i < input.points.size(); ++i) {
    if (i % 7 != 3) kept.push_back(input.points[i]);  // holes between "pixels"
  }
  kept.emplace_back(0.05, 0.05, -5e-3);        // a stray column far away: dropped
  kept.emplace_back(10.6e-3, 10.6e-3, -5e-3);  // a corner-touching cell: no pinch
  input.points = kept;
  const SurfaceResult result = reconstruct_surface(SurfaceMethod::kHeightfield, input);
  expect_closed_outward(result);
  EXPECT_FALSE(self_intersects(result.mesh));
}

const SurfaceMethod kAll[] = {SurfaceMethod::kHull,   SurfaceMethod::kAlpha,
                              SurfaceMethod::kWrap,   SurfaceMethod::kPoisson,
                              SurfaceMethod::kAfront, SurfaceMethod::kHeightfield};

TEST(Degenerate, TooFewPointsFailWithAReason) {
  FruitPoints input;
  input.points = {Vec3(0, 0, -1e-3), Vec3(1e-3, 0, -1e-3), Vec3(0, 1e-3, -1e-3)};
  input.table_normal = Vec3::UnitZ();
  for (const SurfaceMethod method : kAll) {
    const SurfaceResult result = reconstruct_surface(method, input);
    EXPECT_FALSE(result.ok) << surface_method_name(method);
    EXPECT_FALSE(result.failure.empty());
    EXPECT_TRUE(result.mesh.faces.empty());
  }
}

TEST(Degenerate, CoplanarPointsBoundNoVolume) {
  // A flat disc: the polyhedral strategies have no solid to bound.
  FruitPoints input;
  for (const Vec3& p : fibonacci_sphere(500, kRadius)) input.points.emplace_back(p.x(), p.y(), 0);
  // Poisson's solver crashed on them (CGAL assumes a 3D triangulation): refused up front.
  for (const SurfaceMethod method : {SurfaceMethod::kHull, SurfaceMethod::kAlpha,
                                     SurfaceMethod::kAfront, SurfaceMethod::kPoisson}) {
    const SurfaceResult result = reconstruct_surface(method, input);
    EXPECT_FALSE(result.ok) << surface_method_name(method);
    EXPECT_FALSE(result.failure.empty()) << surface_method_name(method);
  }
  // Points on the table have no column above it.
  input.table_normal = Vec3::UnitZ();
  input.table_offset_m = 0.0;
  const SurfaceResult flat = reconstruct_surface(SurfaceMethod::kHeightfield, input);
  EXPECT_FALSE(flat.ok);
  EXPECT_FALSE(flat.failure.empty());
}

TEST(Degenerate, CoincidentPointsFail) {
  FruitPoints input;
  input.points.assign(50, Vec3(0.01, 0.02, 0.3));
  for (const SurfaceMethod method : kAll) {
    const SurfaceResult result = reconstruct_surface(method, input);
    EXPECT_FALSE(result.ok) << surface_method_name(method);
    EXPECT_FALSE(result.failure.empty());
  }
}

TEST(Degenerate, MalformedInputThrows) {
  FruitPoints input;
  input.points = fibonacci_sphere(100, kRadius);
  input.points[5].x() = std::nan("");
  EXPECT_THROW(reconstruct_surface(SurfaceMethod::kAlpha, input), Error);
  input.points[5].x() = 0;
  input.observed = 101;
  EXPECT_THROW(reconstruct_surface(SurfaceMethod::kAlpha, input), Error);
  input.observed = 40;  // 60 mirror images of 40 observed points
  EXPECT_THROW(reconstruct_surface(SurfaceMethod::kAlpha, input), Error);
  input.observed = 0;
  input.normals.assign(99, Vec3::UnitZ());
  EXPECT_THROW(reconstruct_surface(SurfaceMethod::kPoisson, input), Error);
  input.normals.clear();
  SurfaceParams params;
  params.wrap_alpha_spacings = -1;
  EXPECT_THROW(reconstruct_surface(SurfaceMethod::kWrap, input, params), Error);
  params = SurfaceParams{};
  params.poisson_max_vertices_per_point = -1;
  EXPECT_THROW(reconstruct_surface(SurfaceMethod::kPoisson, input, params), Error);
}

TEST(Names, RoundTrip) {
  for (const SurfaceMethod method : kAll) {
    EXPECT_EQ(surface_method_from_name(surface_method_name(method)), method);
  }
  EXPECT_THROW(surface_method_from_name("marching-cubes"), Error);
}

TEST(Spacing, MedianNearestNeighbourOfALattice) {
  std::vector<Vec3> lattice;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) lattice.emplace_back(i * 1e-3, j * 1e-3, 0.3);
  }
  EXPECT_NEAR(median_spacing_m(lattice), 1e-3, 1e-12);
  EXPECT_EQ(median_spacing_m({Vec3::Zero()}), 0.0);
}

}  // namespace
}  // namespace fruitmesh
