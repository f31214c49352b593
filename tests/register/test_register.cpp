// Registration module: descriptors against analytic values and rigid invariance, the SVD fit
// and ICP against closed forms and known transforms (both directions), FPFH matching against
// brute force, and pile detection on a rendered scene of synthetic pears.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <vector>

#include "fruitmesh/core/cloud_io.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/core/kdtree.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/core/primitives.hpp"
#include "fruitmesh/register/features.hpp"
#include "fruitmesh/register/pile.hpp"
#include "fruitmesh/register/registration.hpp"
#include "fruitmesh/register/template.hpp"
#include "fruitmesh/rig/camera.hpp"
#include "fruitmesh/rig/noise.hpp"
#include "fruitmesh/rig/pile.hpp"
#include "fruitmesh/rig/render.hpp"
#include "fruitmesh/rig/synthetic.hpp"
#include "test_support.hpp"

namespace fruitmesh {
namespace {

// Exact arithmetic on well-conditioned data leaves only rounding: a few hundred ulps of
// metre-scale coordinates.
constexpr double kRoundingTolerance = 1e-9;
// The acceptance bound of the issue for a transform registered back from itself.
constexpr double kKnownTransformTolerance = 1e-6;
// FPFH bins are float sums of 100 / n increments: a rigid motion changes only the rounding
// of the pair features, far below one increment.
constexpr float kHistogramTolerance = 1e-3F;

Mat4 make_transform(const Vec3& axis, double angle_rad, const Vec3& t) {
  Mat4 T = Mat4::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle_rad, axis.normalized()).matrix();
  T.topRightCorner<3, 1>() = t;
  return T;
}

Vec3 apply(const Mat4& T, const Vec3& p) {
  return T.topLeftCorner<3, 3>() * p + T.topRightCorner<3, 1>();
}

// Points and their normals moved by T.
void move_points(const Mat4& T, const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                 std::vector<Vec3>& moved, std::vector<Vec3>& moved_normals) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    moved.push_back(apply(T, points[i]));
    moved_normals.push_back(T.topLeftCorner<3, 3>() * normals[i]);
  }
}

// Points of an ellipsoid with semi-axes (a, b, c) and their exact outward normals.
void ellipsoid_points(double a, double b, double c, int subdivisions, std::vector<Vec3>& points,
                      std::vector<Vec3>& normals) {
  const Mesh sphere = make_icosphere(1.0, subdivisions);
  for (const Vec3& u : sphere.vertices) {
    points.emplace_back(a * u.x(), b * u.y(), c * u.z());
    normals.push_back(Vec3(u.x() / a, u.y() / b, u.z() / c).normalized());
  }
}

// Horn's closed form (J. Opt. Soc. Am. A 4(4), 1987): the rotation is the unit quaternion of
// the largest eigenvalue of a 4x4 matrix built from the cross-covariance; independent of the
// SVD route fit_rigid_transform takes.
Mat4 horn_transform(const std::vector<Vec3>& source, const std::vector<Vec3>& target) {
  Vec3 cs = Vec3::Zero(), ct = Vec3::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) {
    cs += source[i];
    ct += target[i];
  }
  cs /= static_cast<double>(source.size());
  ct /= static_cast<double>(source.size());
  Mat3 S = Mat3::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) {
    S += (source[i] - cs) * (target[i] - ct).transpose();
  }
  Eigen::Matrix4d N;
  N << S(0, 0) + S(1, 1) + S(2, 2), S(1, 2) - S(2, 1), S(2, 0) - S(0, 2), S(0, 1) - S(1, 0),
      S(1, 2) - S(2, 1), S(0, 0) - S(1, 1) - S(2, 2), S(0, 1) + S(1, 0), S(2, 0) + S(0, 2),
      S(2, 0) - S(0, 2), S(0, 1) + S(1, 0), -S(0, 0) + S(1, 1) - S(2, 2), S(1, 2) + S(2, 1),
      S(0, 1) - S(1, 0), S(2, 0) + S(0, 2), S(1, 2) + S(2, 1), -S(0, 0) - S(1, 1) + S(2, 2);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(N);
  const Eigen::Vector4d q = eig.eigenvectors().col(3);
  const Mat3 R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  Mat4 T = Mat4::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = ct - R * cs;
  return T;
}

TEST(Curvature, PlaneIsZeroAndIsotropicLatticeIsOneThird) {
  std::vector<Vec3> plane, cube;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) plane.emplace_back(0.001 * i, 0.001 * j, 0.0);
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) cube.emplace_back(0.001 * i, 0.001 * j, 0.001 * k);
    }
  }
  for (double v : surface_variation(KdTree(plane), 9)) EXPECT_NEAR(v, 0.0, kRoundingTolerance);
  // All 27 lattice points: an isotropic covariance, three equal eigenvalues.
  for (double v : surface_variation(KdTree(cube), 27)) {
    EXPECT_NEAR(v, 1.0 / 3.0, kRoundingTolerance);
  }
  EXPECT_THROW(surface_variation(KdTree(cube), 2), Error);
}

TEST(PairFeature, SymmetricInThePairAndZeroOnAPlane) {
  const Vec3 p1(0, 0, 0), p2(0.01, 0.004, 0.002);
  const Vec3 n1 = Vec3(0.1, 0.2, 1).normalized(), n2 = Vec3(-0.3, 0.1, 1).normalized();
  PairFeature a, b;
  ASSERT_TRUE(pair_feature(p1, n1, p2, n2, a));
  ASSERT_TRUE(pair_feature(p2, n2, p1, n1, b));
  EXPECT_NEAR(a.theta, b.theta, kRoundingTolerance);
  EXPECT_NEAR(a.alpha, b.alpha, kRoundingTolerance);
  EXPECT_NEAR(a.phi, b.phi, kRoundingTolerance);
  EXPECT_NEAR(a.distance_m, p2.norm(), kRoundingTolerance);
  // Coplanar points with equal normals: every angle feature is 0.
  ASSERT_TRUE(pair_feature(p1, Vec3::UnitZ(), Vec3(0.01, 0.003, 0), Vec3::UnitZ(), a));
  EXPECT_NEAR(a.theta, 0.0, kRoundingTolerance);
  EXPECT_NEAR(a.alpha, 0.0, kRoundingTolerance);
  EXPECT_NEAR(a.phi, 0.0, kRoundingTolerance);
  EXPECT_FALSE(pair_feature(p1, n1, p1, n2, a));  // coincident points
}

TEST(Fpfh, PlaneFillsTheMiddleBinOfEachBlock) {
  // On a plane every pair feature is 0, which PCL's binning puts in bin floor(11 / 2) = 5 of
  // each block, which PCL's normalisation makes 100.
  std::vector<Vec3> points;
  for (int i = 0; i < 12; ++i) {
    for (int j = 0; j < 12; ++j) points.emplace_back(0.002 * i, 0.002 * j, 0.0);
  }
  const std::vector<Vec3> normals(points.size(), Vec3::UnitZ());
  FeatureParams params;
  params.radius_m = 0.005;
  for (const Fpfh& h : compute_fpfh(KdTree(points), normals, params)) {
    for (std::size_t b = 0; b < kFpfhSize; ++b) {
      EXPECT_NEAR(h[b], b % kFpfhBins == 5 ? 100.0F : 0.0F, kHistogramTolerance);
    }
  }
  // PFH: every pair in bin (2, 2, 2) of 5 per feature, index t + 5 a + 25 p, holding 100.
  constexpr std::size_t kMiddle = 2 + kPfhSplits * 2 + kPfhSplits * kPfhSplits * 2;
  for (const Pfh& h : compute_pfh(KdTree(points), normals, params)) {
    EXPECT_NEAR(h[kMiddle], 100.0F, kHistogramTolerance);
  }
}

TEST(Fpfh, InvariantUnderRigidMotion) {
  std::vector<Vec3> points, normals;
  ellipsoid_points(0.05, 0.035, 0.03, 3, points, normals);
  const Mat4 T = make_transform(Vec3(0.3, -0.5, 0.8), 1.1, Vec3(0.2, -0.1, 0.6));
  std::vector<Vec3> moved, moved_normals;
  move_points(T, points, normals, moved, moved_normals);
  FeatureParams params;
  params.radius_m = 0.02;
  const std::vector<Fpfh> a = compute_fpfh(KdTree(points), normals, params);
  const std::vector<Fpfh> b = compute_fpfh(KdTree(moved), moved_normals, params);
  const std::vector<Pfh> pa = compute_pfh(KdTree(points), normals, params);
  const std::vector<Pfh> pb = compute_pfh(KdTree(moved), moved_normals, params);
  ASSERT_EQ(a.size(), points.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    float block_sum = 0.0F;
    for (std::size_t k = 0; k < kFpfhSize; ++k) {
      EXPECT_NEAR(a[i][k], b[i][k], kHistogramTolerance) << "point " << i << " bin " << k;
      if (k < kFpfhBins) block_sum += a[i][k];
    }
    EXPECT_NEAR(block_sum, 100.0F, kHistogramTolerance);
    float pfh_sum = 0.0F;
    for (std::size_t k = 0; k < kPfhSize; ++k) {
      EXPECT_NEAR(pa[i][k], pb[i][k], kHistogramTolerance);
      pfh_sum += pa[i][k];
    }
    EXPECT_NEAR(pfh_sum, 100.0F, kHistogramTolerance);
  }
  EXPECT_THROW(compute_fpfh(KdTree(points), {}, params), Error);
}

TEST(MutualMatches, AgreeWithBruteForce) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> u(0.0F, 100.0F);
  std::vector<Fpfh> a(300), b(200);
  for (auto* set : {&a, &b}) {
    for (Fpfh& f : *set) {
      for (float& v : f) v = u(rng);
    }
  }
  const auto nearest = [](const Fpfh& q, const std::vector<Fpfh>& in) {
    std::size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < in.size(); ++j) {
      double d = 0.0;
      for (std::size_t k = 0; k < kFpfhSize; ++k) d += std::pow(double(q[k]) - in[j][k], 2);
      if (d < best_d) {
        best_d = d;
        best = j;
      }
    }
    return best;
  };
  std::vector<Correspondence> expected;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::size_t j = nearest(a[i], b);
    if (nearest(b[j], a) == i) expected.push_back({i, j});
  }
  const std::vector<Correspondence> got = mutual_matches(a, b);
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].source, expected[k].source);
    EXPECT_EQ(got[k].target, expected[k].target);
  }
  EXPECT_TRUE(mutual_matches({}, b).empty());
}

TEST(RigidFit, MatchesHornsClosedFormAndRecoversAKnownTransform) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.001);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  const Mat4 T = make_transform(Vec3(1, 2, 3), 2.5, Vec3(0.1, 0.2, -0.3));
  std::vector<Vec3> source, target, noisy;
  for (int i = 0; i < 50; ++i) {
    source.emplace_back(u(rng), u(rng), u(rng));
    target.push_back(apply(T, source.back()));
    noisy.push_back(target.back() + Vec3(noise(rng), noise(rng), noise(rng)));
  }
  EXPECT_LT((fit_rigid_transform(source, target) - T).cwiseAbs().maxCoeff(), kRoundingTolerance);
  EXPECT_LT(
      (fit_rigid_transform(source, noisy) - horn_transform(source, noisy)).cwiseAbs().maxCoeff(),
      kRoundingTolerance);
  // A mirrored target: the best orthogonal map is a reflection, the fit must stay a rotation.
  std::vector<Vec3> mirrored;
  for (const Vec3& p : source) mirrored.emplace_back(-p.x(), p.y(), p.z());
  const Mat4 mirror_fit = fit_rigid_transform(source, mirrored);
  const Mat3 mirror_rotation = mirror_fit.topLeftCorner<3, 3>();
  EXPECT_NEAR(mirror_rotation.determinant(), 1.0, kRoundingTolerance);
  EXPECT_THROW(fit_rigid_transform({Vec3::Zero(), Vec3::UnitX()}, {Vec3::Zero(), Vec3::UnitX()}),
               Error);
  EXPECT_THROW(fit_rigid_transform(source, target, {1.0}), Error);
}

TEST(Icp, PointToPointStepEqualsTheClosedFormOnItsPairs) {
  // Points 10 mm apart moved by 1 mm: each one's nearest target is its own image, so one ICP
  // step must be exactly the closed form on those pairs.
  std::vector<Vec3> target;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      target.emplace_back(0.01 * i, 0.01 * j, 0.002 * std::sin(i + 2.0 * j));
    }
  }
  const Mat4 T = make_transform(Vec3(0.2, 1, 0.4), 0.01, Vec3(0.0006, -0.0004, 0.0003));
  std::vector<Vec3> source;
  for (const Vec3& p : target) source.push_back(apply(T.inverse(), p));
  IcpParams params;
  params.method = IcpMethod::kPointToPoint;
  params.max_iterations = 1;
  const IcpResult one = icp(source, KdTree(target), {}, Mat4::Identity(), params);
  EXPECT_EQ(one.iterations, 1);
  EXPECT_LT((one.T_target_source - horn_transform(source, target)).cwiseAbs().maxCoeff(),
            kRoundingTolerance);
  EXPECT_LT((one.T_target_source - T).cwiseAbs().maxCoeff(), kRoundingTolerance);
}

TEST(Icp, KnownTransformRegisteredBackInBothDirections) {
  std::vector<Vec3> points, normals;
  ellipsoid_points(0.05, 0.035, 0.03, 3, points, normals);
  const Mat4 T = make_transform(Vec3(0.4, 0.1, -0.9), 0.6, Vec3(0.02, -0.05, 0.55));
  std::vector<Vec3> moved, moved_normals;
  move_points(T, points, normals, moved, moved_normals);
  // Start 2 mm and 2 degrees off (turned about the centred set's origin): well inside the
  // basin of an exact point set.
  const Mat4 offset =
      make_transform(Vec3(1, 1, 0), 2.0 * std::numbers::pi / 180.0, Vec3(0.002, -0.001, 0.001));
  for (IcpMethod method : {IcpMethod::kPointToPoint, IcpMethod::kPointToPlane}) {
    IcpParams params;
    params.method = method;
    params.max_iterations = 100;
    params.translation_tolerance_m = 1e-12;
    params.rotation_tolerance_rad = 1e-12;
    const IcpResult forward = icp(points, KdTree(moved), moved_normals, T * offset, params);
    const IcpResult backward = icp(moved, KdTree(points), normals, offset * T.inverse(), params);
    EXPECT_TRUE(forward.converged);
    EXPECT_TRUE(backward.converged);
    EXPECT_LT((forward.T_target_source - T).cwiseAbs().maxCoeff(), kKnownTransformTolerance);
    EXPECT_LT((backward.T_target_source - T.inverse()).cwiseAbs().maxCoeff(),
              kKnownTransformTolerance);
    EXPECT_NEAR(forward.fitness, 1.0, kRoundingTolerance);
    EXPECT_LT(forward.rmse_m, kKnownTransformTolerance);
  }
  IcpParams plane;
  EXPECT_THROW(icp(points, KdTree(moved), {}, T, plane), Error);
  EXPECT_THROW(icp(points, KdTree({}), {}, T, plane), Error);
}

TEST(Icp, PlanarMotionIsRecoveredAndNeverTips) {
  std::vector<Vec3> points, normals;
  ellipsoid_points(0.05, 0.035, 0.03, 3, points, normals);
  IcpParams params;
  params.max_iterations = 100;
  params.translation_tolerance_m = 1e-12;
  params.rotation_tolerance_rad = 1e-12;
  params.planar_normal = Vec3::UnitZ();
  // A planar truth (turned about z, shifted in x and y) from a planar start 2 degrees and
  // 2 mm off: recovered as a free ICP would be.
  const Mat4 T = make_transform(Vec3::UnitZ(), 0.3, Vec3(0.01, -0.02, 0.0));
  std::vector<Vec3> moved, moved_normals;
  move_points(T, points, normals, moved, moved_normals);
  const Mat4 start =
      make_transform(Vec3::UnitZ(), 2.0 * std::numbers::pi / 180.0, Vec3(0.002, 0.001, 0.0)) * T;
  const IcpResult planar = icp(points, KdTree(moved), moved_normals, start, params);
  EXPECT_TRUE(planar.converged);
  EXPECT_LT((planar.T_target_source - T).cwiseAbs().maxCoeff(), kKnownTransformTolerance);
  // A truth tipped 5 degrees out of the plane: every step stays planar, so the result differs
  // from the start by a turn about z and a shift across it only, to rounding.
  const Mat4 tipped =
      make_transform(Vec3::UnitX(), 5.0 * std::numbers::pi / 180.0, Vec3::Zero()) * T;
  std::vector<Vec3> tipped_points, tipped_normals;
  move_points(tipped, points, normals, tipped_points, tipped_normals);
  const IcpResult held = icp(points, KdTree(tipped_points), tipped_normals, start, params);
  const Mat4 motion = held.T_target_source * start.inverse();
  EXPECT_LT((motion.topLeftCorner<3, 3>() * Vec3::UnitZ() - Vec3::UnitZ()).norm(),
            kRoundingTolerance);
  EXPECT_LT(std::abs(motion(2, 3)), kRoundingTolerance);
  IcpParams bad = params;
  bad.planar_normal = Vec3(0, 0, 2);
  EXPECT_THROW(icp(points, KdTree(moved), moved_normals, start, bad), Error);
  bad.planar_normal = Vec3::UnitZ();
  bad.method = IcpMethod::kPointToPoint;
  EXPECT_THROW(icp(points, KdTree(moved), moved_normals, start, bad), Error);
}

TEST(CoarseRegistration, RansacAndCliqueRecoverATransformFromNoisyMatches) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  const Mat4 T = make_transform(Vec3(0, 1, 1), 1.9, Vec3(0.3, 0.0, 0.5));
  std::vector<Vec3> source, target;
  std::vector<Correspondence> pairs;
  for (std::size_t i = 0; i < 60; ++i) {
    source.emplace_back(u(rng), u(rng), u(rng));
    target.push_back(apply(T, source.back()));
  }
  // 20 right pairs among 60, the other 40 point at random targets.
  std::uniform_int_distribution<std::size_t> pick(0, 59);
  for (std::size_t i = 0; i < 60; ++i) pairs.push_back({i, i < 20 ? i : pick(rng)});
  for (CoarseMethod method : {CoarseMethod::kRansac, CoarseMethod::kMaxClique}) {
    CoarseParams params;
    params.method = method;
    params.inlier_distance_m = 0.001;
    const CoarseResult result = coarse_register(source, target, pairs, params);
    ASSERT_FALSE(result.hypotheses.empty());
    EXPECT_GE(result.hypotheses.front().inliers, 20U);
    EXPECT_LT((result.hypotheses.front().T_target_source - T).cwiseAbs().maxCoeff(),
              kRoundingTolerance);
  }
  EXPECT_THROW(coarse_register(source, target, {{0, 99}}), Error);
  EXPECT_TRUE(coarse_register(source, target, {{0, 0}}).hypotheses.empty());
}

TEST(PointPairVoting, RefusesPointsSpanningMoreStepsThanItsKeysCount) {
  // Two points a kilometre apart in 1 mm steps: a million distance bins times 15^3 angle bins
  // is past the 32-bit keys (a template cache found by fuzzing held such points).
  PpfParams params;
  params.distance_step_m = 1e-3;
  const std::vector<Vec3> far = {Vec3::Zero(), Vec3(1000, 0, 0)};
  EXPECT_THROW(PpfModel(far, {Vec3::UnitZ(), Vec3::UnitZ()}, params), Error);
  const std::vector<Vec3> near = {Vec3::Zero(), Vec3(0.1, 0, 0)};
  EXPECT_NO_THROW(PpfModel(near, {Vec3::UnitZ(), Vec3::UnitZ()}, params));
}

TEST(PointPairVoting, FindsThePoseOfAnAsymmetricShape) {
  // An ellipsoid with three different axes moved by T: its best vote clusters are T and its
  // three symmetric twins (turns of 180 degrees about an axis), so one of the best four must
  // put every point back within a fraction of the sampling step.
  std::vector<Vec3> points, normals;
  ellipsoid_points(0.05, 0.035, 0.025, 3, points, normals);
  const Mat4 T = make_transform(Vec3(0.2, 0.7, 0.1), 0.9, Vec3(0.05, 0.0, 0.5));
  std::vector<Vec3> moved, moved_normals;
  move_points(T, points, normals, moved, moved_normals);
  PpfParams params;
  params.distance_step_m = 0.005;
  params.reference_stride = 2;
  const PpfModel model(points, normals, params);
  const std::vector<CoarseHypothesis> poses = model.vote(moved, moved_normals);
  ASSERT_GE(poses.size(), 4U);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < 4; ++k) {
    double worst = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      worst = std::max(worst, (apply(poses[k].T_target_source, points[i]) - moved[i]).norm());
    }
    best = std::min(best, worst);
  }
  // One angle bin (12 degrees) at 5 cm is 1 cm; the reference point's own position is exact.
  EXPECT_LT(best, 0.012);
}

TEST(EulerAngles, RoundTripAndConvention) {
  const double deg = std::numbers::pi / 180.0;
  const Mat3 R =
      (Eigen::AngleAxisd(30 * deg, Vec3::UnitZ()) * Eigen::AngleAxisd(-20 * deg, Vec3::UnitY()) *
       Eigen::AngleAxisd(170 * deg, Vec3::UnitX()))
          .matrix();
  const Vec3 e = euler_xyz_deg(R);
  EXPECT_NEAR(e.x(), 170.0, kRoundingTolerance);
  EXPECT_NEAR(e.y(), -20.0, kRoundingTolerance);
  EXPECT_NEAR(e.z(), 30.0, kRoundingTolerance);
}

// A pile of synthetic pears rendered without noise from 0.45 m.
struct RenderedPile {
  Mesh pear;
  std::vector<Mat4> T_camera_model;
  PointCloud cloud;
};

// fruits[k] posed by T_world_model[k], seen from `height_m` straight above `target`, as the
// cloud of the depth (with `noise`'s model applied when it is given).
RenderedPile render_top_down(const std::vector<const Mesh*>& fruits,
                             const std::vector<Mat4>& T_world_model, const Vec3& target,
                             double height_m, const rig::NoiseParams* noise = nullptr) {
  rig::Scene scene;
  for (std::size_t k = 0; k < fruits.size(); ++k) {
    auto model = std::make_shared<rig::FruitModel>();
    model->mesh = *fruits[k];
    scene.objects.push_back({model, T_world_model[k]});
  }
  rig::Camera camera;
  camera.T_world_camera = rig::top_down_camera_pose(target, height_m, 0.0);
  const rig::RenderedView view = rig::render_view(scene, camera);
  const std::vector<double> depth = noise ? rig::apply_noise(view, *noise).depth_m : view.depth_m;
  RenderedPile out;
  out.pear = *fruits.front();
  for (int v = 0; v < view.height(); ++v) {
    for (int u = 0; u < view.width(); ++u) {
      const double z = depth[static_cast<std::size_t>(v * view.width() + u)];
      if (z > 0.0) out.cloud.points.push_back(view.back_project(u, v, z));
    }
  }
  const Mat4 T_camera_world = rigid_inverse(camera.T_world_camera);
  for (const Mat4& T : T_world_model) out.T_camera_model.push_back(T_camera_world * T);
  return out;
}

RenderedPile render_pile(int count) {
  rig::SyntheticParams sp;
  sp.kind = rig::FruitKind::kPear;
  sp.rings = 32;
  sp.segments = 48;
  const Mesh pear = rig::make_synthetic_fruit(sp).model.mesh;
  rig::PileParams pile_params;
  pile_params.seed = 4;
  const std::vector<const Mesh*> drop(static_cast<std::size_t>(count), &pear);
  const rig::PileResult pile = rig::build_pile(drop, pile_params);
  return render_top_down(drop, pile.T_world_model, Vec3::Zero(), 0.45);
}

// A pear bent sideways along its axis and flattened across it: no symmetry but a mirror plane,
// so its spin about the long axis can be told from a view, if only just (as the YCB pear's
// can: with the spin stage off, two of these six are spun 11 and 178 degrees with a 2 degree
// sigma). The default 16,384 triangles, as the YCB scans have.
Mesh bent_pear() {
  rig::SyntheticParams sp;
  sp.kind = rig::FruitKind::kPear;
  Mesh mesh = rig::make_synthetic_fruit(sp).model.mesh;
  double height = 0.0;
  for (const Vec3& v : mesh.vertices) height = std::max(height, v.z());
  for (Vec3& v : mesh.vertices) {
    const double t = v.z() / height;
    v.x() += 0.08 * height * t * t;  // the neck bends 8% of the length to one side
    v.y() *= 0.92;
  }
  return mesh;
}

// The fruits in a row on the table, 3 mm apart, seen from 0.6 m by the SR300 model (about
// 3 mm axial sigma there).
RenderedPile render_row(const std::vector<const Mesh*>& fruits) {
  rig::PileParams params;
  params.seed = 5;
  params.row_gap_m = 0.003;
  const rig::PileResult row = rig::build_pile(fruits, params);
  Vec3 centre = Vec3::Zero();
  for (const Mat4& T : row.T_world_model) {
    centre += T.topRightCorner<3, 1>() / static_cast<double>(fruits.size());
  }
  const rig::NoiseParams sr300 = rig::noise_preset(rig::NoiseModel::kSr300);
  return render_top_down(fruits, row.T_world_model, Vec3(centre.x(), centre.y(), 0.0), 0.6, &sr300);
}

double rotation_deg(const Mat4& a, const Mat4& b) {
  const Mat3 d = a.topLeftCorner<3, 3>().transpose() * b.topLeftCorner<3, 3>();
  return Eigen::AngleAxisd(d).angle() * 180.0 / std::numbers::pi;
}

TEST(Pile, SpinOfRowFruitIsRightOrAdmitted) {
  const Mesh pear = bent_pear();
  const RenderedPile row = render_row(std::vector<const Mesh*>(6, &pear));
  const PoseTemplate model(row.pear);
  const DetectResult result = detect_objects(model, row.cloud);
  ASSERT_EQ(result.objects.size(), 6U);
  // The acceptance bounds of the registration issue: found within 5 mm and 5 degrees of the
  // axis; the full rotation within 10 degrees, or the error admitted by an alternative within
  // 10 degrees or by twice the reported spin sigma (a 95% interval).
  constexpr double kFoundMm = 5.0, kAxisDeg = 5.0, kRotationDeg = 10.0, kCoverSigmas = 2.0;
  // Resting on the table, the pose is seated on it: the fitted table plane is within its
  // noise (a few tenths of a millimetre after fitting thousands of points) of the true one.
  constexpr double kClearanceM = 1e-3;
  for (const Mat4& truth : row.T_camera_model) {
    const Vec3 centre = apply(truth, model.centroid());
    const DetectedObject* found = &result.objects.front();
    for (const DetectedObject& o : result.objects) {
      if ((o.centre_camera - centre).norm() < (found->centre_camera - centre).norm()) found = &o;
    }
    EXPECT_LT((found->centre_camera - centre).norm() * 1e3, kFoundMm);
    const Vec3 a = truth.topLeftCorner<3, 3>() * model.long_axis();
    const Vec3 b = found->T_camera_model.topLeftCorner<3, 3>() * model.long_axis();
    EXPECT_LT(std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / std::numbers::pi, kAxisDeg);
    const double error = rotation_deg(found->T_camera_model, truth);
    double nearest_alternative = std::numeric_limits<double>::infinity();
    for (const PoseAlternative& alt : found->alternatives) {
      nearest_alternative = std::min(nearest_alternative, rotation_deg(alt.T_camera_model, truth));
      EXPECT_GT(alt.weight, 0.0);
      EXPECT_LT(alt.weight, found->spin_weight + 1e-12);
    }
    EXPECT_TRUE(error < kRotationDeg || nearest_alternative < kRotationDeg ||
                error <= kCoverSigmas * found->axis_sigma_deg)
        << "spun " << error << " deg, sigma " << found->axis_sigma_deg;
    EXPECT_TRUE(found->on_table);
    EXPECT_LT(std::abs(found->clearance_m), kClearanceM);
  }
}

TEST(Pile, MixedRowIsLabelledWithEachFruitsTemplate) {
  // A bent pear and a synthetic strawberry scaled to a comparable size (as the YCB fruit of a
  // mixed pile are: a template half a neighbour's size fits its parts, docs/registration.md),
  // alternating in a row: each fruit must come back once, at its place, with its template.
  const Mesh pear = bent_pear();
  rig::SyntheticParams sp;
  sp.kind = rig::FruitKind::kStrawberry;
  Mesh strawberry = rig::make_synthetic_fruit(sp).model.mesh;
  for (Vec3& v : strawberry.vertices) v *= 1.6;
  const std::vector<const Mesh*> fruits{&pear, &strawberry, &pear, &strawberry};
  const RenderedPile row = render_row(fruits);
  const PoseTemplate pear_model(pear), strawberry_model(strawberry);
  const std::vector<const PoseTemplate*> models{&pear_model, &strawberry_model};
  const DetectResult result = detect_mixed(models, row.cloud);
  ASSERT_EQ(result.objects.size(), fruits.size());
  constexpr double kFoundMm = 5.0;  // the bound on the centre
  for (std::size_t k = 0; k < fruits.size(); ++k) {
    const std::size_t label = fruits[k] == &pear ? 0 : 1;
    const Vec3 centre = apply(row.T_camera_model[k], models[label]->centroid());
    const DetectedObject* found = &result.objects.front();
    for (const DetectedObject& o : result.objects) {
      if ((o.centre_camera - centre).norm() < (found->centre_camera - centre).norm()) found = &o;
    }
    EXPECT_LT((found->centre_camera - centre).norm() * 1e3, kFoundMm) << k;
    EXPECT_EQ(found->template_index, label) << k;
  }
  EXPECT_THROW(detect_mixed({}, row.cloud), Error);
  EXPECT_THROW(detect_mixed({&pear_model, nullptr}, row.cloud), Error);
}

TEST(Pile, FindsEveryPearOfARenderedPileAndOrdersThemByHeight) {
  const RenderedPile pile = render_pile(3);
  const PoseTemplate model(pile.pear);
  const DetectResult result = detect_objects(model, pile.cloud);
  ASSERT_EQ(result.objects.size(), 3U);
  // Noise-free depth leaves the sampling of the template (1% of its size) and the voxel
  // averaging of the scene as the only errors: well under a millimetre and a degree.
  constexpr double kCentreTolerance = 1e-3;
  constexpr double kAxisToleranceDeg = 1.5;
  for (const Mat4& truth : pile.T_camera_model) {
    const Vec3 centre = apply(truth, model.centroid());
    const DetectedObject* found = nullptr;
    for (const DetectedObject& o : result.objects) {
      if (!found || (o.centre_camera - centre).norm() < (found->centre_camera - centre).norm()) {
        found = &o;
      }
    }
    ASSERT_NE(found, nullptr);
    EXPECT_LT((found->centre_camera - centre).norm(), kCentreTolerance);
    const Vec3 a = truth.topLeftCorner<3, 3>() * model.long_axis();
    const Vec3 b = found->T_camera_model.topLeftCorner<3, 3>() * model.long_axis();
    EXPECT_LT(std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / std::numbers::pi,
              kAxisToleranceDeg);
    // A surface of revolution gives ICP nothing about its axis: the figures must say so.
    constexpr double kUnknownSpinDeg = 30.0;
    EXPECT_LT(found->axis_constraint, 0.05);
    EXPECT_TRUE(found->axis_sigma_deg > kUnknownSpinDeg || !found->alternatives.empty())
        << found->axis_sigma_deg;
  }
  for (std::size_t k = 0; k < result.objects.size(); ++k) {
    EXPECT_EQ(result.objects[k].pick_order, static_cast<int>(k) + 1);
  }
  // Highest first, up to the tie band inside which the more visible fruit goes first.
  const double tie = DetectParams{}.height_tie_factor * model.extents_m()[2];
  for (std::size_t k = 1; k < result.objects.size(); ++k) {
    EXPECT_LE(result.objects[k].height_m, result.objects[k - 1].height_m + tie);
  }
  DetectParams two;
  two.count = 2;
  EXPECT_EQ(detect_objects(model, pile.cloud, two).objects.size(), 2U);
  EXPECT_THROW(detect_objects(model, PointCloud{}), Error);
  EXPECT_THROW(PoseTemplate(Mesh{}), Error);
  Mesh broken = make_icosphere(0.03, 1);
  broken.faces.front()[0] = static_cast<std::uint32_t>(broken.vertices.size());
  EXPECT_THROW(PoseTemplate{broken}, Error);
}

/// Every figure of two detections alike, to the bit: the same search on the same numbers.
void expect_same_detection(const DetectResult& a, const DetectResult& b) {
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t k = 0; k < a.objects.size(); ++k) {
    EXPECT_EQ(a.objects[k].T_camera_model, b.objects[k].T_camera_model) << k;
    EXPECT_EQ(a.objects[k].pick_order, b.objects[k].pick_order) << k;
    EXPECT_EQ(a.objects[k].spin_weight, b.objects[k].spin_weight) << k;
    EXPECT_EQ(a.objects[k].axis_sigma_deg, b.objects[k].axis_sigma_deg) << k;
    EXPECT_EQ(a.objects[k].alternatives.size(), b.objects[k].alternatives.size()) << k;
  }
}

TEST(Pile, SpinsResolvedInParallelAreTheSequentialOnes) {
  const RenderedPile pile = render_pile(3);
  const PoseTemplate model(pile.pear);
  DetectParams one_thread;
  one_thread.threads = 1;
  DetectParams two_threads;
  two_threads.threads = 2;
  expect_same_detection(detect_objects(model, pile.cloud, one_thread),
                        detect_objects(model, pile.cloud, two_threads));
  DetectParams negative;
  negative.threads = -1;
  EXPECT_THROW(detect_objects(model, pile.cloud, negative), Error);
}

TEST(TemplateCache, ReadsBackTheSameTemplateAndRefusesAStaleOne) {
  const RenderedPile pile = render_pile(3);
  const test::TempDir dir;
  const std::filesystem::path mesh_file = dir.path() / "pear.ply";
  const std::filesystem::path cache = dir.path() / "pear.template";
  write_mesh(mesh_file, pile.pear);
  const TemplateParams params{.fpfh = true};
  // Prepared and written, then read back: the same template, hence the same detection.
  const PoseTemplate prepared = cached_template(mesh_file, cache, params);
  ASSERT_TRUE(std::filesystem::exists(cache));
  const PoseTemplate read = cached_template(mesh_file, cache, params);
  EXPECT_EQ(read.centroid(), prepared.centroid());
  EXPECT_EQ(read.axes(), prepared.axes());
  EXPECT_EQ(read.rest_directions(), prepared.rest_directions());
  EXPECT_EQ(read.dense().points(), prepared.dense().points());
  EXPECT_EQ(read.features().size(), prepared.features().size());
  EXPECT_EQ(read.pairs().pairs(), prepared.pairs().pairs());
  expect_same_detection(detect_objects(prepared, pile.cloud), detect_objects(read, pile.cloud));
  // Stale: other settings, another mesh; broken: truncated, not a cache at all.
  EXPECT_THROW(cached_template(mesh_file, cache, TemplateParams{.fpfh = false}), Error);
  Mesh other = pile.pear;
  other.vertices.front().x() += 1e-3;
  write_mesh(mesh_file, other);
  EXPECT_THROW(cached_template(mesh_file, cache, params), Error);
  const std::string bytes = test::read_text(cache);
  const std::filesystem::path truncated = dir.path() / "truncated.template";
  write_file_atomically(truncated, bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(read_template_cache(truncated, file_hash(mesh_file), params), Error);
  EXPECT_THROW(read_template_cache(mesh_file, file_hash(mesh_file), params), Error);
}

TEST(RegisterCommand, JsonContractBaseFrameAndBadInput) {
  const RenderedPile pile = render_pile(3);
  const test::TempDir dir;
  write_mesh(dir / "pear.ply", pile.pear);
  write_cloud(dir / "scene.ply", pile.cloud);
  // Base frame: the camera turned half a turn about z and lifted by 1 m.
  test::write_text(dir / "T.json", "[[-1,0,0,0],[0,-1,0,0],[0,0,1,1],[0,0,0,1]]");
  const std::string args = "register --template '" + (dir / "pear.ply").string() + "' --scene '" +
                           (dir / "scene.ply").string() + "' --json";
  const test::CommandResult camera = test::run_command(args);
  ASSERT_EQ(camera.exit_code, 0) << camera.err;
  const nlohmann::json j = nlohmann::json::parse(camera.out);
  ASSERT_EQ(j["objects"].size(), 3U);
  for (const char* key :
       {"T_camera_model", "position_mm", "euler_deg", "fitness", "rmse_mm", "pick_order",
        "axis_ambiguity", "score", "alternatives", "support", "clearance_mm"}) {
    EXPECT_TRUE(j["objects"][0].contains(key)) << key;
  }
  int on_table = 0;
  for (const auto& o : j["objects"]) {
    EXPECT_TRUE(o["support"] == "table" || o["support"] == "other") << o["support"];
    on_table += o["support"] == "table" ? 1 : 0;
    EXPECT_GT(o["score"].get<double>(), 0.0);
    EXPECT_LE(o["score"].get<double>(), 1.0);
    for (const auto& alt : o["alternatives"]) {
      EXPECT_EQ(alt["T_camera_model"].size(), 4U);
      EXPECT_LE(alt["score"].get<double>(), o["score"].get<double>());
    }
  }
  EXPECT_GT(on_table, 0);  // the pile's lowest pear lies on the table
  EXPECT_EQ(j["objects"][0]["template"], (dir / "pear.ply").string());
  ASSERT_EQ(j["templates"].size(), 1U);
  EXPECT_EQ(j["templates"][0]["file"], (dir / "pear.ply").string());
  EXPECT_TRUE(j.contains("timings_ms"));
  const test::CommandResult base =
      test::run_command(args + " --T-base-camera '" + (dir / "T.json").string() + "'");
  ASSERT_EQ(base.exit_code, 0) << base.err;
  const nlohmann::json b = nlohmann::json::parse(base.out);
  EXPECT_EQ(b["frame"], "base");
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& pc = j["objects"][k]["position_mm"];
    const auto& pb = b["objects"][k]["position_mm"];
    // The same run twice (seeded, one thread): identical poses, mapped by T exactly.
    EXPECT_NEAR(pb[0].get<double>(), -pc[0].get<double>(), kRoundingTolerance);
    EXPECT_NEAR(pb[1].get<double>(), -pc[1].get<double>(), kRoundingTolerance);
    EXPECT_NEAR(pb[2].get<double>(), pc[2].get<double>() + 1000.0, kRoundingTolerance);
  }
  test::write_text(dir / "bad.json", "[[1,0,0,0],[0,2,0,0],[0,0,1,0],[0,0,0,1]]");
  const test::CommandResult bad =
      test::run_command(args + " --T-base-camera '" + (dir / "bad.json").string() + "'");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err.rfind("fruitmesh: error: ", 0), 0U) << bad.err;
  EXPECT_TRUE(bad.out.empty());
}

}  // namespace
}  // namespace fruitmesh
