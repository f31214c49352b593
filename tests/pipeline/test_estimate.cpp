// The whole chain against analytic truth: exact scans of a sphere and of an ellipsoid lying on
// its side complete to their true volumes; the mirror halves what the hull alone misses.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>
#include <string>

#include "analytic_scan.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/core/primitives.hpp"
#include "fruitmesh/pipeline/estimate.hpp"
#include "fruitmesh/rig/all_sides.hpp"
#include "segment/synthetic_scene.hpp"

namespace fruitmesh {
namespace {

double ellipsoid_volume_cm3(const Vec3& axes) {
  return 4.0 / 3.0 * std::numbers::pi * axes.x() * axes.y() * axes.z() * 1e6;
}

// The acceptance bound. A top view sees a sphere down to its silhouette, slightly above the
// equator (the camera is at a finite distance), and the hull of the sampled points is
// inscribed: both bias the volume low, by 0.4-1.9% measured at 0.25-0.45 m.
constexpr double kCompletionRelTol = 0.02;
// Without a table the mirror plane is the widest ring found by the meridian circles
// (silhouette_widest_z): exact on a sphere, so the same inscribed-hull and perspective bias
// as on the table remains: measured -0.5 to -1.2% at 0.25-0.45 m, bound as there at 2%.
constexpr double kNoTableRelTol = 0.02;

/// The paper's chain (mirror-hull) tuned for perfect data, as these tests are about its
/// completion; the default's height field has tests of its own below. Outlier
/// removal at 4 sigma: on a noise-free scan the lowest visible ring is a one-dimensional curve
/// whose 20 nearest neighbours spread along it, so the paper's 3 sigma removes it although it
/// is no outlier (docs/pipeline.md, section 3). No veil filter: an exact scan has no flying
/// pixels and keeps the surface seen edge-on, which a real camera does not return. No
/// smoothing: exact points carry no noise to average away, and the rim's one-sided
/// neighbourhoods would only pull it inward.
EstimateParams noise_free_params() {
  EstimateParams params;
  params.strategy = strategy_from_name("mirror-hull");
  params.smoothing_k = 0;
  params.segment.thin_cell_m = 0.0;  // every sample: thinning is a speed setting, tested below
  params.surface.hull.thin_cell_m = 0.0;
  params.segment.outliers.alpha = 4.0;
  params.segment.veil.max_incidence_deg = 90.0;
  return params;
}

/// A 16 mm sphere on a table `table_z` from the camera.
test::AnalyticScene sphere_scene(double table_z) {
  test::AnalyticScene scene;
  scene.table_z_m = table_z;
  scene.semi_axes_m = Vec3(0.016, 0.016, 0.016);
  return scene;
}

TEST(Estimate, SphereRestingOnTheTableCompletesToItsVolume) {
  for (double table_z : {0.25, 0.35, 0.45}) {
    const test::AnalyticScene scene = sphere_scene(table_z);
    const EstimateResult r = estimate_fruit(test::analytic_scan(scene), noise_free_params());
    const double truth = ellipsoid_volume_cm3(scene.semi_axes_m);
    EXPECT_NEAR(r.features.volume_cm3, truth, kCompletionRelTol * truth) << "table at " << table_z;
    EXPECT_TRUE(r.watertight);
    EXPECT_TRUE(r.completion_converged);
    // D of eq. 12: the visible cap's centroid lies between the sphere's top and its centre.
    EXPECT_GT(r.features.depth_m, table_z - 2 * 0.016);
    EXPECT_LT(r.features.depth_m, table_z - 0.016);
    // The plane lies below the centroid by less than the diameter.
    EXPECT_GT(r.z_plane_m, 0.0);
    EXPECT_LT(r.z_plane_m, 2 * 0.016);
  }
}

/// The scan with its table taken away: a fruit hanging in front of the camera.
PointCloud without_table(const test::AnalyticScene& scene) {
  PointCloud cloud = test::analytic_scan(scene);
  PointCloud fruit;
  for (const Vec3& p : cloud.points) {
    if (p.z() < scene.table_z_m - 1e-9) fruit.points.push_back(p);  // table points: z = table_z
  }
  return fruit;
}

TEST(Estimate, ASphereWithNoTableCompletesAboutItsSilhouette) {
  for (double table_z : {0.25, 0.35, 0.45}) {
    const test::AnalyticScene scene = sphere_scene(table_z);
    const PointCloud hanging = without_table(scene);
    const double truth = ellipsoid_volume_cm3(scene.semi_axes_m);
    for (Support support : {Support::kAuto, Support::kNone}) {
      EstimateParams params = noise_free_params();
      params.segment.support = support;
      const EstimateResult r = estimate_fruit(hanging, params);
      EXPECT_FALSE(r.on_table);
      EXPECT_TRUE(std::isnan(r.z_plane_m));
      EXPECT_EQ(r.completion_plane, "silhouette");
      EXPECT_TRUE(r.watertight);
      RecordProperty("no_table_error_at_" + std::to_string(static_cast<int>(table_z * 100)) + "cm",
                     std::to_string(r.features.volume_cm3 / truth - 1));
      EXPECT_NEAR(r.features.volume_cm3, truth, kNoTableRelTol * truth) << "at " << table_z;
    }
    EstimateParams table_only = noise_free_params();
    table_only.segment.support = Support::kTable;
    EXPECT_THROW(estimate_fruit(hanging, table_only), Error);
  }
}

// SR300-like noise (1.6 mm at 0.45 m), the default chain: the same sphere hanging and lying on
// a table, ten noise seeds each. Both completions see the same visible half, but the table
// pins the hidden side where the widest ring must be extrapolated from the noisy profile:
// measured -1.2% mean and 2.1% sd hanging against +3.6% and 0.6% on the table
// (docs/pipeline.md, "No table"). The bounds hold the hanging figures near what was measured.
constexpr double kHangingMeanBound = 0.06, kHangingSdBound = 0.05;

TEST(Estimate, ANoisySphereWithNoTableIsClosedAndNearItsVolume) {
  constexpr double r = 0.016, kTableZ = 0.35;
  const double truth = ellipsoid_volume_cm3(Vec3::Constant(r));
  double hanging_sum = 0, hanging_sq = 0, table_sum = 0, table_sq = 0;
  constexpr int kSeeds = 10;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    test::Scene scene;
    scene.ellipsoids.push_back(test::sphere_on_table(r, kTableZ));
    const double on_table =
        estimate_fruit(test::render(scene, {}, {0.0016, static_cast<std::uint64_t>(seed)}).cloud)
                .features.volume_cm3 /
            truth -
        1;
    scene.table.reset();
    const EstimateResult hanging =
        estimate_fruit(test::render(scene, {}, {0.0016, static_cast<std::uint64_t>(seed)}).cloud);
    EXPECT_FALSE(hanging.on_table);
    EXPECT_TRUE(hanging.watertight);
    const double e = hanging.features.volume_cm3 / truth - 1;
    hanging_sum += e;
    hanging_sq += e * e;
    table_sum += on_table;
    table_sq += on_table * on_table;
  }
  const double hanging_mean = hanging_sum / kSeeds, table_mean = table_sum / kSeeds;
  const double hanging_sd = std::sqrt(hanging_sq / kSeeds - hanging_mean * hanging_mean);
  const double table_sd = std::sqrt(table_sq / kSeeds - table_mean * table_mean);
  RecordProperty("hanging_mean", std::to_string(hanging_mean));
  RecordProperty("hanging_sd", std::to_string(hanging_sd));
  RecordProperty("table_mean", std::to_string(table_mean));
  RecordProperty("table_sd", std::to_string(table_sd));
  EXPECT_LT(std::abs(hanging_mean), kHangingMeanBound);
  EXPECT_LT(hanging_sd, kHangingSdBound);
}

TEST(Estimate, EllipsoidLyingOnItsSideCompletesToItsVolume) {
  for (double table_z : {0.25, 0.35, 0.45}) {
    test::AnalyticScene scene;
    scene.table_z_m = table_z;
    scene.semi_axes_m = Vec3(0.014, 0.022, 0.013);  // long axis horizontal (y), short vertical
    const EstimateResult r = estimate_fruit(test::analytic_scan(scene), noise_free_params());
    const double truth = ellipsoid_volume_cm3(scene.semi_axes_m);
    EXPECT_NEAR(r.features.volume_cm3, truth, kCompletionRelTol * truth) << "table at " << table_z;
    // The fruit frame's y is the long axis: the box is longest along y.
    EXPECT_GT(r.features.aabb_y_m, r.features.aabb_x_m);
  }
}

TEST(Estimate, ThinningCostsTheVolumeLittle) {
  // The pipeline's speed settings (0.7 mm cells before segmentation, 2 mm before the hull)
  // against every sample, on the same exact scans: the hull of thinned points is inscribed in
  // the full one, so thinning can only lose volume, by about a facet sagitta s^2 / (8 R)
  // over R (0.3% for s = 2 mm, R = 13 mm): measured 0.44-0.57% at 0.25-0.45 m (0.21-0.24%
  // with 1.5 mm cells). 1% bounds it with room for other shapes.
  constexpr double kThinningRelLoss = 0.01;
  for (double table_z : {0.25, 0.35, 0.45}) {
    test::AnalyticScene scene;
    scene.table_z_m = table_z;
    scene.semi_axes_m = Vec3(0.014, 0.022, 0.013);
    const PointCloud scan = test::analytic_scan(scene);
    EstimateParams thinned = noise_free_params();
    thinned.segment.thin_cell_m = EstimateParams{}.segment.thin_cell_m;
    thinned.surface.hull.thin_cell_m = EstimateParams{}.surface.hull.thin_cell_m;
    const double full = estimate_fruit(scan, noise_free_params()).features.volume_cm3;
    const double thin = estimate_fruit(scan, thinned).features.volume_cm3;
    EXPECT_LT(thin, full * (1 + 1e-12)) << table_z;
    EXPECT_GT(thin, full * (1 - kThinningRelLoss)) << table_z;
    RecordProperty("thinning_loss_percent_at_" + std::to_string(static_cast<int>(table_z * 100)),
                   std::to_string(100 * (1 - thin / full)));
  }
}

TEST(Estimate, OffAxisEllipsoidStaysWithinThreePercent) {
  // 5 mm off the optical axis the camera sees one flank lower than the other, which the
  // paper's symmetric completion cannot know: measured -2.1 to -2.4% at 0.25-0.45 m.
  constexpr double kOffAxisRelTol = 0.03;
  test::AnalyticScene scene;
  scene.semi_axes_m = Vec3(0.014, 0.022, 0.013);
  scene.centre_offset_m = Vec3(0.004, -0.003, 0);
  const EstimateResult r = estimate_fruit(test::analytic_scan(scene), noise_free_params());
  const double truth = ellipsoid_volume_cm3(scene.semi_axes_m);
  EXPECT_NEAR(r.features.volume_cm3, truth, kOffAxisRelTol * truth);
}

TEST(Estimate, HullAloneMissesTheHiddenHalf) {
  test::AnalyticScene scene;
  scene.semi_axes_m = Vec3(0.016, 0.016, 0.016);
  EstimateParams hull_only;
  hull_only.strategy = strategy_from_name("hull");
  const double truth = ellipsoid_volume_cm3(scene.semi_axes_m);
  hull_only.segment = noise_free_params().segment;
  hull_only.smoothing_k = 0;
  const double hull = estimate_fruit(test::analytic_scan(scene), hull_only).features.volume_cm3;
  // The camera sees the cap down to its silhouette, which a finite distance puts above the
  // equator, and the grazing samples near it are sparse: the hull of the visible points holds
  // 36-41% of the sphere (measured at 0.25-0.45 m), well short of the whole.
  EXPECT_GT(hull, 0.3 * truth);
  EXPECT_LT(hull, 0.5 * truth);
}

TEST(Estimate, MeshIsClosedInTheCameraFrame) {
  test::AnalyticScene scene;
  for (const Strategy method : {EstimateParams{}.strategy, strategy_from_name("mirror-hull")}) {
    EstimateParams params;
    params.strategy = method;
    const EstimateResult r = estimate_fruit(test::analytic_scan(scene), params);
    const MeshTopology t = analyze_topology(r.mesh_camera);
    EXPECT_TRUE(t.closed && t.oriented) << strategy_name(method);
    // In the camera frame the mesh sits where the fruit is: its deepest point on the table, its
    // nearest at the fruit's top, which the default presses toward the table by the shape
    // factor (2 mm: noise-free points, smoothing and the hull's thinning).
    const double top_height =
        (method.completion == Completion::kShapeFactor ? kHeightfieldShapeFactor : 1.0) * 2 *
        scene.semi_axes_m.z();
    double z_min = 1e9, z_max = -1e9;
    for (const Vec3& v : r.mesh_camera.vertices) {
      z_min = std::min(z_min, v.z());
      z_max = std::max(z_max, v.z());
    }
    EXPECT_NEAR(z_max, scene.table_z_m, 0.002) << strategy_name(method);
    EXPECT_NEAR(z_min, scene.table_z_m - top_height, 0.002) << strategy_name(method);
    EXPECT_NEAR(signed_volume_m3(r.mesh_camera) * 1e6, r.features.volume_cm3, 1e-9);
  }
}

TEST(Estimate, TheDefaultIsTheHeightFieldPressedByTheShapeFactor) {
  // A spheroid lying with its axis level: its height field holds 5/3 pi a b c against the
  // solid's 4/3 pi a b c (every column reaches the table), so the default gives 1.25 times the
  // shape factor, 1.07, of the truth; the grid's quarter-cell outline and the rim seen edge-on
  // move it by about 2%, so 3% bounds it while telling it from the raw 1.25.
  constexpr double kDefaultRelTol = 0.03;
  test::AnalyticScene scene;
  scene.semi_axes_m = Vec3(0.014, 0.022, 0.013);
  EstimateParams field = noise_free_params();
  field.strategy = strategy_from_name("heightfield");
  EstimateParams scaled = noise_free_params();
  scaled.strategy = strategy_from_name("heightfield-scaled");
  const PointCloud scan = test::analytic_scan(scene);
  const EstimateResult raw = estimate_fruit(scan, field), r = estimate_fruit(scan, scaled);
  EXPECT_NEAR(r.features.volume_cm3, kHeightfieldShapeFactor * raw.features.volume_cm3, 1e-9);
  EXPECT_STREQ(strategy_name(r.strategy), "heightfield-scaled");
  const double truth = ellipsoid_volume_cm3(scene.semi_axes_m);
  const double expected = 1.25 * kHeightfieldShapeFactor * truth;
  EXPECT_NEAR(r.features.volume_cm3, expected, kDefaultRelTol * expected);
  EXPECT_NEAR(signed_volume_m3(r.mesh_camera) * 1e6, r.features.volume_cm3, 1e-9);
}

TEST(Estimate, TheDefaultHandsOverToTheMirrorWhenTheViewIsOblique) {
  // 0.2 m off the optical axis from 0.33 m the ray to the fruit is 31 degrees off the table
  // normal, past kHeightfieldMaxTiltDeg; on the axis it is 0.
  test::AnalyticScene scene;
  EstimateParams params = noise_free_params();
  params.strategy = strategy_from_name("heightfield-scaled");
  EXPECT_STREQ(strategy_name(estimate_fruit(test::analytic_scan(scene), params).strategy),
               "heightfield-scaled");
  scene.centre_offset_m = Vec3(0.2, 0, 0);
  scene.table_half_width_m = 0.05;
  const EstimateResult oblique = estimate_fruit(test::analytic_scan(scene), params);
  EXPECT_STREQ(strategy_name(oblique.strategy), "mirror-hull");
  EXPECT_EQ(oblique.completion_plane, "paper");
}

TEST(Estimate, RefusesACloudWithoutFruit) {
  test::AnalyticScene scene;
  scene.semi_axes_m = Vec3(1e-4, 1e-4, 1e-4);  // far below a pixel: the camera sees only table
  EXPECT_THROW(estimate_fruit(test::analytic_scan(scene)), Error);
}

TEST(Strategy, EveryNameStandsForOnePairAndBack) {
  std::set<std::string> names;
  for (const NamedStrategy& entry : offered_strategies()) {
    EXPECT_TRUE(names.insert(entry.name).second) << entry.name;
    EXPECT_EQ(strategy_from_name(entry.name), entry.strategy) << entry.name;
    EXPECT_STREQ(strategy_name(entry.strategy), entry.name);
  }
  EXPECT_EQ(names.size(), offered_strategies().size());
  EXPECT_STREQ(strategy_name(Strategy{}), "heightfield-scaled");
  EXPECT_STREQ(strategy_name({SurfaceMethod::kHull, Completion::kMirror}), "mirror-hull");
  EXPECT_THROW(strategy_from_name("mirror-foo"), Error);
  // A height field is closed by the table: there is nothing to mirror under it.
  const Strategy mirrored_field{SurfaceMethod::kHeightfield, Completion::kMirror};
  EXPECT_THROW(strategy_name(mirrored_field), Error);
  EstimateParams params;
  params.strategy = mirrored_field;
  EXPECT_THROW(estimate_fruit(test::analytic_scan(test::AnalyticScene{}), params), Error);
}

TEST(Estimate, ACloudFromAllSidesIsClosedWithoutCompletion) {
  // A 25 mm sphere sampled all around with 0.5 mm noise, 0.4 m in front of the camera: seen
  // from all sides, so neither the veil filter nor a mirror; Poisson's surface through the
  // noise's middle.
  constexpr double kRadius = 0.025;
  PointCloud cloud = rig::sample_all_sides(make_icosphere(kRadius, 5), 20000, 0.0005, 2);
  for (Vec3& p : cloud.points) p += Vec3(0.01, -0.02, 0.4);
  const EstimateResult r = estimate_fruit(cloud);
  EXPECT_EQ(r.completion_plane, "all-sides");
  EXPECT_STREQ(strategy_name(r.strategy), "poisson");
  EXPECT_FALSE(r.on_table);
  EXPECT_TRUE(r.watertight);
  EXPECT_EQ(r.points.veil_removed, 0u);
  // The icosphere is 0.06% smaller than the sphere; the smoothing onto 20-point planes pulls a
  // curved surface in by about a tenth of a millimetre (docs/pipeline.md): 1.5% allowed, -0.4%
  // measured on the YCB fruit.
  const double sphere_cm3 = 4.0 / 3.0 * std::numbers::pi * std::pow(kRadius, 3) * 1e6;
  EXPECT_NEAR(r.features.volume_cm3, sphere_cm3, 0.015 * sphere_cm3);
  // The mirror strategies drop their mirror: mirror-hull closes by the hull alone, which wraps
  // the noise's outside and so lies above the truth.
  EstimateParams hull;
  hull.strategy = strategy_from_name("mirror-hull");
  const EstimateResult h = estimate_fruit(cloud, hull);
  EXPECT_STREQ(strategy_name(h.strategy), "hull");
  EXPECT_EQ(h.completion_plane, "all-sides");
  EXPECT_GT(h.features.volume_cm3, sphere_cm3);
  EXPECT_LT(h.features.volume_cm3, 1.1 * sphere_cm3);
}

}  // namespace
}  // namespace fruitmesh
