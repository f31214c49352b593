// Normals against analytic ones: a plane's normal everywhere, a sphere's radial direction,
// always facing the viewpoint.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/normals.hpp"

namespace fruitmesh {
namespace {

// A random rotation's matrix times diag(eigenvalues) times its transpose.
Mat3 with_eigenvalues(const Vec3& eigenvalues, std::mt19937& rng) {
  std::normal_distribution<double> gauss(0, 1);
  const Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
  const Mat3 r = q.normalized().toRotationMatrix();
  return r * eigenvalues.asDiagonal() * r.transpose();
}

// Against Eigen's iterative (QL) solver on covariances of every shape a neighbourhood can
// have: thin planes (the normals we need), exact planes, round blobs, and lines (no normal).
TEST(SmallestEigenpair, MatchesEigensIterativeSolver) {
  // The smallest eigenvalue agrees to this fraction of the largest: both solvers are backward
  // stable, so each is off by a few ulps of the matrix's norm.
  constexpr double kValueTol = 1e-13;
  // The other two come from a quadratic, whose roots lose half their digits when they nearly
  // coincide (sqrt of the rounding, ~1e-8): they only have to tell a plane from a line.
  constexpr double kUpperValueTol = 3e-8;
  // The eigenvector's error is the matrix's rounding over the gap to the middle eigenvalue;
  // every planar case below has a gap of at least 1e-3 of the largest, so 1e-10 in |cos|
  // leaves four orders of magnitude of margin.
  constexpr double kVectorTol = 1e-10;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<Vec3> spectra = {{1e-6, 1.0, 2.0},  {0.0, 0.5, 1.0},  {0.01, 0.3, 0.9},
                                     {1e-3, 1.0, 1.0},  {0.2, 0.21, 1.0}, {1e-12, 1e-3, 1.0},
                                     {4e-8, 1e-6, 3e-6}};
  for (int trial = 0; trial < 200; ++trial) {
    for (const Vec3& spectrum : spectra) {
      const double unit = std::pow(10.0, -8.0 * u(rng));  // from m^2 of millimetre patches up
      const Mat3 a = with_eigenvalues(spectrum * unit, rng);
      const Eigen::SelfAdjointEigenSolver<Mat3> reference(a);
      const SmallestEigenpair got = smallest_eigenpair(a);
      const double largest = reference.eigenvalues()(2);
      EXPECT_NEAR(got.smallest, reference.eigenvalues()(0), kValueTol * largest);
      EXPECT_NEAR(got.middle, reference.eigenvalues()(1), kUpperValueTol * largest);
      EXPECT_NEAR(got.largest, largest, kUpperValueTol * largest);
      EXPECT_NEAR(got.vector.norm(), 1.0, 1e-15);
      EXPECT_NEAR(std::abs(got.vector.dot(reference.eigenvectors().col(0))), 1.0, kVectorTol)
          << spectrum.transpose();
    }
  }
  // A line has a double zero eigenvalue: its middle one is zero to rounding, which is what
  // tells the plane fit that no normal exists.
  const SmallestEigenpair line = smallest_eigenpair(with_eigenvalues({0, 0, 1e-6}, rng));
  EXPECT_LT(line.middle, 1e-12 * line.largest);
  EXPECT_EQ(smallest_eigenpair(Mat3::Zero()).vector, Vec3::Zero());
  // Only the upper triangle is read.
  Mat3 upper = with_eigenvalues({0.01, 0.5, 1.0}, rng);
  const SmallestEigenpair full = smallest_eigenpair(upper);
  upper.triangularView<Eigen::StrictlyLower>().setConstant(7.0);
  EXPECT_EQ(smallest_eigenpair(upper).vector, full.vector);
}

TEST(Normals, PlaneAndSphereMatchTheirAnalyticNormals) {
  std::vector<Vec3> plane;
  for (int i = 0; i < 30; ++i) {
    for (int j = 0; j < 30; ++j) plane.emplace_back(0.001 * i, 0.001 * j, 0.35 + 0.0005 * i);
  }
  const Vec3 truth = Vec3(-0.5, 0, 1).normalized();  // z = 0.35 + 0.5 x, facing the origin: -z
  const KdTree plane_tree(plane);
  for (const Vec3& n : estimate_normals(plane_tree)) {
    // Exact planar neighbourhoods: the eigenvector is the normal to rounding.
    EXPECT_NEAR(std::abs(n.dot(truth)), 1.0, 1e-9);
    EXPECT_LT(n.z(), 0.0);  // toward the camera at the origin
  }

  std::mt19937 rng(2);
  std::normal_distribution<double> gauss(0, 1);
  const Vec3 centre(0, 0, 0.3);
  std::vector<Vec3> sphere;
  for (int i = 0; i < 4000; ++i)
    sphere.push_back(centre + 0.02 * Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized());
  const KdTree sphere_tree(sphere);
  const std::vector<Vec3> normals = estimate_normals(sphere_tree, {.k = 12, .viewpoint = centre});
  for (std::size_t i = 0; i < sphere.size(); ++i) {
    // Twelve neighbours span ~1.4 mm of a 20 mm sphere; random sampling leaves some of them
    // on one side of the point, which tilts the fitted plane by up to ~4 degrees (measured
    // cos >= 0.9974); 0.995 allows 5.7 degrees.
    EXPECT_GT(normals[i].dot((centre - sphere[i]).normalized()), 0.995);
  }
  EXPECT_THROW(estimate_normals(KdTree({Vec3::Zero(), Vec3::UnitX()})), Error);
}

TEST(Smoothing, HalvesSensorLikeNoiseAlongTheNormal) {
  // A plane z = 0.35 on a 0.7 mm grid (an SR300 pixel pitch) with 1 mm Gaussian depth noise,
  // about the SR300's at 0.35 m. The 20 neighbours span only 1.8 mm, so their plane is itself
  // noisy and the residual falls to 0.53 mm (measured), not to 1 / sqrt(20); 0.6 mm bounds it.
  std::mt19937 rng(8);
  std::normal_distribution<double> noise(0, 0.001);
  std::vector<Vec3> points;
  for (int i = 0; i < 60; ++i) {
    for (int j = 0; j < 60; ++j) points.emplace_back(0.0007 * i, 0.0007 * j, 0.35 + noise(rng));
  }
  const std::vector<Vec3> smoothed = smooth_to_local_planes(KdTree(points), 20);
  double squares = 0;
  for (const Vec3& p : smoothed) squares += (p.z() - 0.35) * (p.z() - 0.35);
  EXPECT_LT(std::sqrt(squares / static_cast<double>(smoothed.size())), 0.0006);
  EXPECT_THROW(smooth_to_local_planes(KdTree(points), 2), Error);
}

// Samples of a torus (tube radius r about a circle of radius R in the xy plane) with their
// true outward normals: a closed surface no single viewpoint sees whole, and not star-shaped,
// so the direction from the centroid is inward on the hole's side.
struct Samples {
  std::vector<Vec3> points, normals;
};
Samples torus_samples(double R, double r, std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(0, 2 * std::numbers::pi), unit(0, 1);
  Samples s;
  while (s.points.size() < n) {
    const double u = angle(rng), v = angle(rng);
    // Uniform by area: the tube's circumference at v scales as R + r cos v.
    if (unit(rng) * (R + r) > R + r * std::cos(v)) continue;
    const Vec3 out(std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v));
    s.points.push_back(Vec3((R + r * std::cos(v)) * std::cos(u),
                            (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)) +
                       Vec3(0, 0, 0.4));
    s.normals.push_back(out);
  }
  return s;
}

TEST(OutwardNormals, ASphereAndATorusAreOrientedOutward) {
  // A sphere's samples: every normal outward and along the radius.
  std::mt19937 rng(3);
  std::normal_distribution<double> gauss;
  std::vector<Vec3> sphere;
  const Vec3 centre(0.01, -0.02, 0.4);
  for (int i = 0; i < 4000; ++i) {
    sphere.push_back(centre + 0.03 * Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized());
  }
  const std::vector<Vec3> on_sphere = outward_normals(sphere, 20);
  for (std::size_t i = 0; i < sphere.size(); ++i) {
    // Twenty samples over a 3 cm sphere's 4000 span about 5 degrees: the plane's tilt from
    // the true normal stays within a few degrees (cos 10 degrees = 0.985).
    EXPECT_GT(on_sphere[i].dot((sphere[i] - centre).normalized()), 0.985) << i;
  }
  // A torus (R 30 mm, r 12 mm): the propagation crosses the hole's side, where "away from the
  // centroid" is inward; every normal within 15 degrees of the true one.
  const Samples torus = torus_samples(0.03, 0.012, 6000, 5);
  const std::vector<Vec3> on_torus = outward_normals(torus.points, 20);
  std::size_t outward = 0;
  for (std::size_t i = 0; i < torus.points.size(); ++i) {
    outward += on_torus[i].dot(torus.normals[i]) > std::cos(15 * std::numbers::pi / 180);
  }
  EXPECT_EQ(outward, torus.points.size());
}

TEST(OutwardNormals, BadInputIsRefused) {
  const std::vector<Vec3> few = {Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(0, 1, 1)};
  EXPECT_THROW(outward_normals(few, 20), Error);
  EXPECT_THROW(outward_normals(few, 2), Error);
  std::vector<Vec3> with_nan(30, Vec3(0, 0, 1));
  for (std::size_t i = 0; i < with_nan.size(); ++i)
    with_nan[i].x() = 0.001 * static_cast<double>(i);
  with_nan[4].y() = NAN;
  EXPECT_THROW(outward_normals(with_nan, 10), Error);
}

}  // namespace
}  // namespace fruitmesh
