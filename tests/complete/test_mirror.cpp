#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "fruitmesh/complete/mirror.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/frame/fruit_frame.hpp"
#include "fruitmesh/segment/segment.hpp"
#include "segment/synthetic_scene.hpp"

namespace fruitmesh {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// The upper half (the side a camera above sees) of an axis-aligned ellipsoid with semi-axes
// `semi` (x, y, z), sampled on `rings` latitude rings from the top pole down to and including
// the equator, `segments` (a multiple of 4) points per ring, so the extreme points
// (0, -+semi.y, 0) of the equator are samples. Returned in a fruit frame: shifted so the
// centroid is the origin; `centre` receives the ellipsoid centre there, and the placement
// plane the ellipsoid rests on is z = centre.z + semi.z.
PointCloud upper_half(const Vec3& semi, int rings, int segments, Vec3& centre) {
  PointCloud cloud;
  cloud.points.emplace_back(0.0, 0.0, -semi.z());
  for (int i = 1; i <= rings; ++i) {
    const double theta = 0.5 * kPi * i / rings;  // from the top pole
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * kPi * j / segments;
      cloud.points.emplace_back(semi.x() * std::sin(theta) * std::cos(phi),
                                semi.y() * std::sin(theta) * std::sin(phi),
                                -semi.z() * std::cos(theta));
    }
  }
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : cloud.points) mean += p;
  mean /= static_cast<double>(cloud.size());
  for (Vec3& p : cloud.points) p -= mean;
  centre = -mean;
  return cloud;
}

// |implicit radius - 1| scaled to metres: the distance-like error of p from the ellipsoid.
double off_surface_m(const Vec3& p, const Vec3& centre, const Mat3& axes, const Vec3& semi) {
  const Vec3 q = (axes.transpose() * (p - centre)).cwiseQuotient(semi);
  return std::abs(q.norm() - 1.0) * semi.minCoeff();
}

double max_off_surface_m(const MirrorResult& r, const Vec3& centre, const Mat3& axes,
                         const Vec3& semi) {
  double worst = 0;
  for (std::size_t i = r.original_points; i < r.completed.size(); ++i) {
    worst = std::max(worst, off_surface_m(r.completed.points[i], centre, axes, semi));
  }
  return worst;
}

// Largest angle, over 2000 directions spread evenly on the sphere (Fibonacci), from a
// direction to the nearest completed point as seen from the centre: the hole size.
double largest_hole_deg(const MirrorResult& r, const Vec3& centre, const Vec3& semi) {
  double worst = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const double z = 1 - 2 * (i + 0.5) / n, rho = std::sqrt(1 - z * z);
    const double phi = i * kPi * (3 - std::sqrt(5.0));
    const Vec3 dir(rho * std::cos(phi), rho * std::sin(phi), z);
    double best = kPi;
    for (const Vec3& p : r.completed.points) {
      const Vec3 unit = (p - centre).cwiseQuotient(semi).normalized();
      best = std::min(best, std::acos(std::clamp(unit.dot(dir), -1.0, 1.0)));
    }
    worst = std::max(worst, best);
  }
  return worst / kDeg;
}

// 24 rings over 90 deg and 96 segments: samples 3.75 deg apart, so no direction is farther
// than about half a diagonal (2.7 deg) from one; 3 deg allows for the ellipsoid's stretch.
constexpr double kSampledHoleDeg = 3.0;

TEST(MirrorComplete, HalfSphereCompletesToTheWholeSphere) {
  const double r = 0.015;
  Vec3 centre;
  const PointCloud half = upper_half(Vec3::Constant(r), 24, 96, centre);
  const double z_plane = centre.z() + r;
  MirrorParams tight;
  tight.tolerance_m = 1e-9;
  const MirrorResult m = mirror_complete(half, z_plane, tight);
  ASSERT_TRUE(m.converged);
  EXPECT_LT(std::abs(m.gap_m), tight.tolerance_m);
  // The symmetry plane is the horizontal one through the centre: it pivots about the tip P1
  // = (0, -r, centre.z), and z_mid at y_max = r must come out as centre.z. A z_mid error e
  // tilts the plane by e / 2r and moves mirrored points by about e: 1e-9 bisection tolerance.
  constexpr double kPlaneTol_m = 1e-8;
  EXPECT_NEAR(m.z_middle_m, centre.z(), kPlaneTol_m);
  EXPECT_NEAR(std::abs(m.plane_normal.z()), 1.0, 1e-12);
  EXPECT_NEAR(m.plane_point.y(), centre.y() - r, 1e-15);
  EXPECT_LT(max_off_surface_m(m, centre, Mat3::Identity(), Vec3::Constant(r)), kPlaneTol_m);
  // The union covers both hemispheres, and spans 2r in z from the top to the plane.
  EXPECT_LT(largest_hole_deg(m, centre, Vec3::Constant(r)), kSampledHoleDeg);
  double z_lo = 1, z_hi = -1;
  for (const Vec3& p : m.completed.points)
    z_lo = std::min(z_lo, p.z()), z_hi = std::max(z_hi, p.z());
  EXPECT_NEAR(z_hi - z_lo, 2 * r, kPlaneTol_m);
  EXPECT_NEAR(z_hi, z_plane, kPlaneTol_m);
  ASSERT_EQ(m.completed.size(), 2 * half.size());
  EXPECT_EQ(m.original_points, half.size());
  for (std::size_t i = 0; i < half.size(); ++i) EXPECT_EQ(m.completed.points[i], half.points[i]);
}

TEST(MirrorComplete, BisectionStopsWithinTheDefaultTolerance) {
  // A sphere cap seen only down to 10 deg above the equator: P1 sits 2.6 mm above the centre,
  // so the first midpoint of eq. 9 is not the answer and the bisection has to work.
  const double r = 0.015;
  PointCloud cap;
  for (int i = 0; i <= 16; ++i) {
    const double theta = 80.0 * kDeg * i / 16;
    for (int j = 0; j < (i == 0 ? 1 : 64); ++j) {
      const double phi = 2 * kPi * j / 64;
      cap.points.emplace_back(r * std::sin(theta) * std::cos(phi),
                              r * std::sin(theta) * std::sin(phi), -r * std::cos(theta));
    }
  }
  const MirrorResult m = mirror_complete(cap, r);  // sphere centred at the origin, plane z = r
  ASSERT_TRUE(m.converged);
  EXPECT_LT(std::abs(m.gap_m), MirrorParams{}.tolerance_m);
  EXPECT_GT(m.iterations, 1);
  EXPECT_LT(m.iterations, 20);  // a 30 mm bracket halves to 0.1 mm in about 9 steps
  EXPECT_GT(m.z_middle_m, -r);
  EXPECT_LT(m.z_middle_m, r);
  double deepest = -1;
  for (std::size_t i = m.original_points; i < m.completed.size(); ++i) {
    deepest = std::max(deepest, m.completed.points[i].z());
  }
  EXPECT_DOUBLE_EQ(deepest - r, m.gap_m);  // the reported gap is the deepest mirrored point's
}

TEST(MirrorComplete, EllipsoidLyingOnItsSideCompletesExactly) {
  // A strawberry-sized prolate shape on its side: long axis along the frame's y (as the
  // frame's PCA puts it), 44 x 28 x 24 mm.
  const Vec3 semi(0.014, 0.022, 0.012);
  Vec3 centre;
  const PointCloud half = upper_half(semi, 24, 96, centre);
  MirrorParams tight;
  tight.tolerance_m = 1e-9;
  const MirrorResult m = mirror_complete(half, centre.z() + semi.z(), tight);
  ASSERT_TRUE(m.converged);
  constexpr double kPlaneTol_m = 1e-8;  // as for the sphere
  EXPECT_NEAR(m.z_middle_m, centre.z(), kPlaneTol_m);
  EXPECT_LT(max_off_surface_m(m, centre, Mat3::Identity(), semi), kPlaneTol_m);
  EXPECT_LT(largest_hole_deg(m, centre, semi), kSampledHoleDeg);
}

// A sphere of radius r centred at the origin, seen from above down to `cut_deg` from its top
// (fruit frame: z down, so the top pole is at z = -r): `rings` rings, `segments` points each.
PointCloud sphere_cap(double r, double cut_deg, int rings, int segments) {
  PointCloud cap;
  cap.points.emplace_back(0.0, 0.0, -r);
  for (int i = 1; i <= rings; ++i) {
    const double theta = cut_deg * kDeg * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * kPi * j / segments;
      cap.points.emplace_back(r * std::sin(theta) * std::cos(phi),
                              r * std::sin(theta) * std::sin(phi), -r * std::cos(theta));
    }
  }
  return cap;
}

TEST(RimPlane, FindsTheEquatorBelowAGrazingCutSphereCap) {
  // A sphere seen from above down to 78 deg from its top, as grazing dropout leaves it: the rim
  // (lowest ring) is r cos 78 deg = 3.1 mm above the equator, where the sphere is widest.
  constexpr double r = 0.015, kCutDeg = 78.0;
  const PointCloud cap = sphere_cap(r, kCutDeg, 156, 180);
  const RimPlane rim = fit_rim_plane(cap);
  constexpr double kRimTol_m = 1e-9;  // the rim points are samples of the lowest ring
  EXPECT_NEAR(rim.a, -r * std::cos(kCutDeg * kDeg), kRimTol_m);
  EXPECT_NEAR(rim.b, 0.0, kRimTol_m);
  EXPECT_NEAR(rim.c, 0.0, kRimTol_m);
  // The band above the rim is fitted by a quadratic in height, the circle's approximation near
  // its widest point; over a band of 3 mm on a 15 mm circle that extrapolates 0.44 mm short
  // (measured). 0.5 mm allows it: a sixth of the drop, a thirtieth of the radius.
  constexpr double kDropTol_m = 5e-4;
  EXPECT_NEAR(rim.widest_z_at_origin(), 0.0, kDropTol_m);
  RecordProperty("widest_ring_error_mm", std::to_string(rim.widest_z_at_origin() * 1e3));
}

// With no table the widest ring is found by a conic fitted to each sector's meridian: on a
// sphere every meridian is a circle about the centre, so the fit is exact even on a cap cut
// well above the equator.
TEST(SilhouetteWidest, FindsASpheresEquatorBelowAGrazingCut) {
  constexpr double r = 0.015, kCutDeg = 78.0;
  const PointCloud cap = sphere_cap(r, kCutDeg, 156, 180);
  constexpr double kExactTol_m = 1e-9;  // normal equations of a 3-unknown fit on exact samples
  EXPECT_NEAR(silhouette_widest_z(cap), 0.0, kExactTol_m);
  const MirrorResult m = silhouette_mirror_complete(cap);
  EXPECT_EQ(m.plane, MirrorPlane::kSilhouette);
  EXPECT_EQ(m.completed.size(), 2 * cap.size());
  for (std::size_t i = m.original_points; i < m.completed.size(); ++i) {
    EXPECT_NEAR(m.completed.points[i].norm(), r, kExactTol_m);  // the images lie on the sphere
  }
}

// An ellipsoid with an axis along the view has meridians that are ellipses centred level with
// its centre, which the fit's conic is: exact on a cap cut a fifth of the depth semi-axis above
// the equator when the ellipsoid is no deeper than it is wide across the view (oblate). A
// prolate one, deeper than a round section allows, is held at the round-section bound: short of
// its centre, by less than its depth's excess over its width.
TEST(SilhouetteWidest, AnEllipsoidsCutCapMirrorsAboutItsCentre) {
  for (const Vec3& semi : {Vec3(0.02, 0.014, 0.011), Vec3(0.015, 0.015, 0.02)}) {
    Vec3 centre;
    PointCloud half = upper_half(semi, 48, 96, centre);
    std::erase_if(half.points, [&](const Vec3& p) { return p.z() > centre.z() - 0.2 * semi.z(); });
    const double error_m = silhouette_widest_z(half) - centre.z();
    constexpr double kExactTol_m = 1e-9;  // as for the sphere
    if (semi.z() <= std::min(semi.x(), semi.y())) {
      EXPECT_NEAR(error_m, 0.0, kExactTol_m) << semi.transpose();
    } else {
      EXPECT_LT(error_m, 0.0) << semi.transpose();
      EXPECT_GT(error_m, -(semi.z() - std::min(semi.x(), semi.y()))) << semi.transpose();
    }
  }
}

TEST(SilhouetteWidest, RefusesTooLittleRimAndBadParameters) {
  PointCloud line;
  for (int i = 0; i < 50; ++i) line.points.emplace_back(0.001 * i, 0.0, 0.0001 * i);
  EXPECT_THROW(silhouette_widest_z(line), Error);  // one sector holds every point
  EXPECT_THROW(silhouette_widest_z(sphere_cap(0.015, 78.0, 20, 36), {.sectors = 2}), Error);
  EXPECT_THROW(silhouette_widest_z(sphere_cap(0.015, 78.0, 20, 36), {.band_fraction = 0}), Error);
}

TEST(RimPlane, ProfileThatKeepsNarrowingDownwardHasNoDrop) {
  // A cone, tip up, seen down to its base ring: every point above the rim is narrower by a
  // linear amount (beta = 0), so nothing says the profile widens below the rim.
  constexpr double kRadius = 0.015, kHeight = 0.03;
  PointCloud cone;
  for (int i = 0; i <= 60; ++i) {
    const double t = static_cast<double>(i) / 60;  // 0 at the tip, 1 at the base ring
    for (int j = 0; j < 120; ++j) {
      const double phi = 2 * kPi * j / 120;
      cone.points.emplace_back(t * kRadius * std::cos(phi), t * kRadius * std::sin(phi),
                               -kHeight * (1 - t));
    }
  }
  const RimPlane rim = fit_rim_plane(cone);
  EXPECT_NEAR(rim.a, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(rim.widest_drop_m, 0.0);
}

TEST(RimPlane, RejectsBadParameters) {
  PointCloud three;
  three.points = {Vec3(0.01, 0, 0), Vec3(-0.01, 0.01, 0), Vec3(-0.01, -0.01, 0)};
  EXPECT_THROW(fit_rim_plane(three, {.sectors = 2}), Error);
  EXPECT_THROW(fit_rim_plane(three, {.band_fraction = 0.0}), Error);
  EXPECT_THROW(fit_rim_plane(three, {.max_meridian_radius = 0.0}), Error);
  PointCloud one_sector;
  one_sector.points = {Vec3(0.01, 0, 0), Vec3(0.02, 0, 0), Vec3(0.03, 0, 0)};
  EXPECT_THROW(fit_rim_plane(one_sector), Error);
}

TEST(MirrorComplete, StandingRuleKeepsThePaperPlaneForLyingShapes) {
  // The ellipsoid on its side: the rim (the sampled equator) is the paper's plane itself, and
  // with the rim not below it the paper's completion stands.
  const Vec3 semi(0.014, 0.022, 0.012);
  Vec3 centre;
  const PointCloud half = upper_half(semi, 24, 96, centre);
  const MirrorResult m = mirror_complete(half, centre.z() + semi.z());
  EXPECT_EQ(m.plane, MirrorPlane::kPaper);
  EXPECT_EQ(m.clamped_points, 0U);
}

TEST(MirrorComplete, RimMirrorClampsImagesOntoThePlane) {
  // The sphere cap of 78 deg standing on a table 5 mm below its equator: the mirror about the
  // equator reaches the full radius below it, so images deeper than the table are clamped.
  constexpr double r = 0.015;
  const PointCloud cap = sphere_cap(r, 78.0, 78, 90);
  const double table = 0.005;
  const MirrorResult m = rim_mirror_complete(cap, table);
  EXPECT_EQ(m.plane, MirrorPlane::kRim);
  EXPECT_GT(m.clamped_points, 0U);
  double deepest = -1;
  for (const Vec3& p : m.completed.points) deepest = std::max(deepest, p.z());
  EXPECT_DOUBLE_EQ(deepest, table);
  // The paper's bisection pivots about the cap's lowest side point and must bring the top to
  // the table, far above the equator; the standing rule sees the rim below that plane.
  EXPECT_EQ(mirror_complete(cap, table).plane, MirrorPlane::kRim);
}

TEST(MirrorComplete, HorizontalBaselineIsExactForShapesSymmetricAboutTheirEquator) {
  const Vec3 semi(0.014, 0.022, 0.012);
  Vec3 centre;
  const PointCloud half = upper_half(semi, 12, 48, centre);
  const MirrorResult m = horizontal_mirror_complete(half, centre.z() + semi.z());
  EXPECT_TRUE(m.converged);
  EXPECT_EQ(m.iterations, 0);
  EXPECT_NEAR(m.gap_m, 0.0, 1e-15);
  EXPECT_NEAR(m.z_middle_m, centre.z(), 1e-15);
  EXPECT_LT(max_off_surface_m(m, centre, Mat3::Identity(), semi), 1e-15);
}

// The whole pipeline on a rendered scene: segment, frame, complete; truth is the shape.
struct PipelineOutcome {
  MirrorResult mirror;
  FruitFrame frame;
  double rms_off_m = 0, max_off_m = 0;
  double hole_deg = 0;          // largest_hole_deg of the completion, in the shape's axes
  double visible_hole_deg = 0;  // the same for the visible cloud alone (when asked for)
};

PipelineOutcome run_pipeline(const test::Ellipsoid& e, double table_z, double noise, double q = 1.0,
                             bool coverage = false) {
  test::Scene scene;
  scene.table = test::Table{Vec3::UnitZ(), table_z};
  scene.ellipsoids.push_back(e);
  const SegmentResult seg = segment_fruit(test::render(scene, {}, {noise, 31}).cloud);
  PipelineOutcome out;
  out.frame = compute_fruit_frame(seg.fruit, seg.plane.plane);
  MirrorParams mp;
  mp.contact_quantile = q;
  out.mirror = mirror_complete(out.frame, mp);
  const Mat4 T_fruit_camera = out.frame.T_camera_fruit.inverse();
  const Vec3 centre = (T_fruit_camera * e.centre.homogeneous()).head<3>();
  const Mat3 axes = T_fruit_camera.topLeftCorner<3, 3>() * e.axes;
  double sum_sq = 0;
  const std::size_t n = out.mirror.completed.size() - out.mirror.original_points;
  for (std::size_t i = out.mirror.original_points; i < out.mirror.completed.size(); ++i) {
    const double d = off_surface_m(out.mirror.completed.points[i], centre, axes, e.semi_m);
    sum_sq += d * d;
    out.max_off_m = std::max(out.max_off_m, d);
  }
  out.rms_off_m = std::sqrt(sum_sq / static_cast<double>(n));
  if (!coverage) return out;
  MirrorResult local = out.mirror;  // in the shape's own axes, centred
  for (Vec3& p : local.completed.points) p = axes.transpose() * (p - centre);
  out.hole_deg = largest_hole_deg(local, Vec3::Zero(), e.semi_m);
  local.completed.points.resize(local.original_points);
  out.visible_hole_deg = largest_hole_deg(local, Vec3::Zero(), e.semi_m);
  return out;
}

// SR300-like depth noise, sigma(z) = 1.6 mm (z / 0.45 m)^2.
constexpr double kSr300NoiseAt045_m = 0.0016;
double sr300_sigma_m(double z) { return kSr300NoiseAt045_m * std::pow(z / 0.45, 2); }

// Noise-free renders: a perspective camera sees a sphere down to the tangent cone, 2-3 deg
// above its equator, so P1 sits a fraction of a millimetre above the ideal plane; measured
// max 0.05 mm off the sphere, z extent within 0.08 mm of 2r.
constexpr double kNoiselessSphereOff_m = 1e-4;
constexpr double kNoiselessExtentTol_m = 2e-4;
constexpr double kNoiselessSphereHoleDeg = 30.0;

// With noise, the paper's criterion (the single deepest mirrored point) follows the noisiest
// top point: the mirror lands about that point's excursion short, and mirrored points carry
// their own noise. Measured RMS off the sphere 1.7-1.8 sigma at 0.25-0.45 m; 2.5 sigma allowed.
constexpr double kNoisyRmsSigmas = 2.5;

double z_extent_m(const PointCloud& c) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec3& p : c.points) lo = std::min(lo, p.z()), hi = std::max(hi, p.z());
  return hi - lo;
}

TEST(MirrorPipeline, RenderedSphereCompletesToTheSphere) {
  const double r = 0.015;
  for (double table_z : {0.25, 0.35, 0.45}) {
    const PipelineOutcome o =
        run_pipeline(test::sphere_on_table(r, table_z), table_z, 0.0, 1.0, true);
    EXPECT_TRUE(o.mirror.converged) << table_z;
    EXPECT_LT(o.max_off_m, kNoiselessSphereOff_m) << table_z;
    EXPECT_NEAR(z_extent_m(o.mirror.completed), 2 * r, kNoiselessExtentTol_m) << table_z;
    // Coverage: the visible cap alone leaves the lower hemisphere open (a hole of ~90 deg
    // around the bottom); the completion closes all but a wedge at the tip side. P1 is the
    // last sample before the silhouette, ~12 deg above the equator where rays graze the
    // sphere, and the plane through it and the centre tilts by as much: measured 27 deg.
    EXPECT_GT(o.visible_hole_deg, 80.0) << table_z;
    EXPECT_LT(o.hole_deg, kNoiselessSphereHoleDeg) << table_z;
    const std::string at = "_at_" + std::to_string(static_cast<int>(table_z * 100)) + "cm";
    RecordProperty("max_off_sphere_mm" + at, std::to_string(o.max_off_m * 1e3));
    RecordProperty("hole_deg" + at, std::to_string(o.hole_deg));
    RecordProperty("iterations" + at, o.mirror.iterations);
    // The completion maps back to the camera: the mirrored bottom rests on the table.
    const PointCloud camera = transform_cloud(o.mirror.completed, o.frame.T_camera_fruit);
    double deepest = 0;
    for (const Vec3& p : camera.points) deepest = std::max(deepest, p.z());
    EXPECT_NEAR(deepest, table_z, MirrorParams{}.tolerance_m + 1e-5) << table_z;
  }
}

TEST(MirrorPipeline, NoisySphereAndTheRobustContactQuantile) {
  const double r = 0.015;
  for (double table_z : {0.25, 0.35, 0.45}) {
    const test::Ellipsoid sphere = test::sphere_on_table(r, table_z);
    const PipelineOutcome paper = run_pipeline(sphere, table_z, kSr300NoiseAt045_m);
    const PipelineOutcome robust = run_pipeline(sphere, table_z, kSr300NoiseAt045_m, 0.99);
    EXPECT_TRUE(paper.mirror.converged);
    EXPECT_TRUE(robust.mirror.converged);
    EXPECT_LT(paper.rms_off_m, kNoisyRmsSigmas * sr300_sigma_m(table_z)) << table_z;
    const std::string at = "_at_" + std::to_string(static_cast<int>(table_z * 100)) + "cm";
    RecordProperty("rms_off_sphere_mm_max" + at, std::to_string(paper.rms_off_m * 1e3));
    RecordProperty("rms_off_sphere_mm_q099" + at, std::to_string(robust.rms_off_m * 1e3));
    // The 99th percentile ignores the few deepest mirrored points: measured 35-65% of the
    // paper criterion's RMS error at every height.
    EXPECT_LT(robust.rms_off_m, 0.75 * paper.rms_off_m) << table_z;
  }
}

TEST(MirrorPipeline, RenderedEllipsoidOnItsSide) {
  // 44 x 28 x 24 mm lying on a level table at 0.35 m, long axis at 35 deg in the image; and
  // the same tipped 10 deg about its short horizontal axis (one end down).
  for (double tilt_deg : {0.0, 10.0}) {
    test::Ellipsoid e;
    e.semi_m = Vec3(0.022, 0.014, 0.012);
    e.axes = test::rot_z(35 * kDeg) *
             Eigen::AngleAxisd(tilt_deg * kDeg, Vec3::UnitY()).toRotationMatrix();
    const double half_height = (e.axes * e.semi_m.asDiagonal()).row(2).norm();
    e.centre = Vec3(0.002, 0.001, 0.35 - half_height);  // lowest point on the table
    const PipelineOutcome clean = run_pipeline(e, 0.35, 0.0);
    EXPECT_TRUE(clean.mirror.converged);
    // Level: the camera sees each end of the long axis only down to ~0.4 mm above the
    // equator (its rays graze them at ~4 deg), so P1 and the mirror sit that much high and the
    // bisection tilts the plane to reach the table: measured RMS 0.49 mm. Tipped: 0.05 mm.
    EXPECT_LT(clean.rms_off_m, tilt_deg == 0.0 ? 6e-4 : 1e-4) << tilt_deg;
    const PipelineOutcome noisy = run_pipeline(e, 0.35, kSr300NoiseAt045_m);
    EXPECT_TRUE(noisy.mirror.converged);
    EXPECT_LT(noisy.rms_off_m, kNoisyRmsSigmas * sr300_sigma_m(0.35)) << tilt_deg;
    const std::string tilt = "_tilt_" + std::to_string(static_cast<int>(tilt_deg)) + "deg";
    RecordProperty("rms_off_mm_clean" + tilt, std::to_string(clean.rms_off_m * 1e3));
    RecordProperty("rms_off_mm_noisy" + tilt, std::to_string(noisy.rms_off_m * 1e3));
  }
}

TEST(MirrorComplete, ReportsAFailedBracket) {
  // A small flat patch 10 cm above its plane: no plane through P1 can mirror it that deep,
  // so the bisection runs to its cap pressed against z_upper, short of the plane.
  PointCloud patch;
  for (int i = -5; i <= 5; ++i)
    for (int j = -10; j <= 10; ++j) patch.points.emplace_back(0.001 * i, 0.001 * j, 0.0);
  MirrorParams p;
  p.max_iterations = 30;
  const MirrorResult m = mirror_complete(patch, 0.1, p);
  EXPECT_FALSE(m.converged);
  EXPECT_EQ(m.iterations, 30);
  EXPECT_LT(m.gap_m, -0.05);
  EXPECT_NEAR(m.z_middle_m, 0.1, 1e-6);
  EXPECT_EQ(m.completed.size(), 2 * patch.size());
}

TEST(MirrorComplete, ReflectsNormalsRepeatsColoursAndMatchesTheFrameOverload) {
  Vec3 centre;
  PointCloud half = upper_half(Vec3::Constant(0.015), 6, 16, centre);
  for (const Vec3& p : half.points) {
    half.normals.push_back((p - centre).normalized());
    half.colors.push_back(Rgb8{10, 20, 30});
  }
  FruitFrame frame;
  frame.cloud = half;
  frame.z_plane_m = centre.z() + 0.015;
  const MirrorResult a = mirror_complete(half, frame.z_plane_m);
  const MirrorResult b = mirror_complete(frame);
  EXPECT_EQ(a.completed.points, b.completed.points);
  ASSERT_EQ(a.completed.normals.size(), a.completed.size());
  ASSERT_EQ(a.completed.colors.size(), a.completed.size());
  for (std::size_t i = a.original_points; i < a.completed.size(); ++i) {
    // The mirror of a sphere about a plane through its centre is the sphere, and the mirror
    // of an outward normal is the outward normal at the mirrored point (to the bisection's
    // default tolerance over the radius: 0.1 mm / 15 mm).
    const Vec3 outward = (a.completed.points[i] - centre).normalized();
    EXPECT_GT(a.completed.normals[i].dot(outward), 1 - 1e-4);
    EXPECT_EQ(a.completed.colors[i], (Rgb8{10, 20, 30}));
  }
}

std::string error_of(const PointCloud& cloud, double z_plane, const MirrorParams& p = {}) {
  try {
    mirror_complete(cloud, z_plane, p);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(MirrorCompleteErrors, DegenerateInputs) {
  PointCloud two;
  two.points = {Vec3(0, 0, 0), Vec3(0, 0.01, 0)};
  EXPECT_NE(error_of(two, 0.01).find("at least 3 points"), std::string::npos);
  PointCloud flat_y;  // every point at the same y
  flat_y.points = {Vec3(0, 0, 0), Vec3(0.01, 0, 0), Vec3(0, 0, 0.005)};
  EXPECT_NE(error_of(flat_y, 0.01).find("no extent along y"), std::string::npos);
  PointCloud ok = two;
  ok.points.emplace_back(0.01, 0.005, -0.002);
  EXPECT_NE(error_of(ok, -0.002).find("not below the fruit"), std::string::npos);
  EXPECT_NE(error_of(ok, std::numeric_limits<double>::quiet_NaN()).find("not below"),
            std::string::npos);
  MirrorParams bad;
  bad.contact_quantile = 0;
  EXPECT_NE(error_of(ok, 0.01, bad).find("quantile"), std::string::npos);
  bad.contact_quantile = 1.5;
  EXPECT_NE(error_of(ok, 0.01, bad).find("quantile"), std::string::npos);
  bad = {};
  bad.tolerance_m = 0;
  EXPECT_NE(error_of(ok, 0.01, bad).find("must be positive"), std::string::npos);
  bad = {};
  bad.max_iterations = 0;
  EXPECT_NE(error_of(ok, 0.01, bad).find("must be positive"), std::string::npos);
  PointCloud nan = ok;
  nan.points[1].z() = std::numeric_limits<double>::infinity();
  EXPECT_NE(error_of(nan, 0.01).find("point 1"), std::string::npos);
  EXPECT_THROW(horizontal_mirror_complete(two, 0.01), Error);
  EXPECT_THROW(horizontal_mirror_complete(ok, -0.01), Error);
}

}  // namespace
}  // namespace fruitmesh
