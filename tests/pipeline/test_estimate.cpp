// The whole chain against analytic truth: exact scans of a sphere and of an ellipsoid lying on
// its side complete to their true volumes; the mirror halves what the hull alone misses.

#include <gtest/gtest.h>

#include <numbers>

#include "analytic_scan.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/pipeline/estimate.hpp"

namespace fruitmesh {
namespace {

double ellipsoid_volume_cm3(const Vec3& axes) {
  return 4.0 / 3.0 * std::numbers::pi * axes.x() * axes.y() * axes.z() * 1e6;
}

// The acceptance bound. A top view sees a sphere down to its silhouette, slightly above the
// equator (the camera is at a finite distance), and the hull of the sampled points is
// inscribed: both bias the volume low, by 0.4-1.9% measured at 0.25-0.45 m.
constexpr double kCompletionRelTol = 0.02;

/// The default chain tuned for perfect data, as these tests are about completion. Outlier
/// removal at 4 sigma: on a noise-free scan the lowest visible ring is a one-dimensional curve
/// whose 20 nearest neighbours spread along it, so the paper's 3 sigma removes it although it
/// is no outlier (docs/pipeline.md, section 3). No veil filter: an exact scan has no flying
/// pixels and keeps the surface seen edge-on, which a real camera does not return. No
/// smoothing: exact points carry no noise to average away, and the rim's one-sided
/// neighbourhoods would only pull it inward.
EstimateParams noise_free_params() {
  EstimateParams params;
  params.smoothing_k = 0;
  params.segment.thin_cell_m = 0.0;  // every sample: thinning is a speed setting, tested below
  params.hull.thin_cell_m = 0.0;
  params.segment.outliers.alpha = 4.0;
  params.segment.veil.max_incidence_deg = 90.0;
  return params;
}

TEST(Estimate, SphereRestingOnTheTableCompletesToItsVolume) {
  for (double table_z : {0.25, 0.35, 0.45}) {
    test::AnalyticScene scene;
    scene.table_z_m = table_z;
    scene.semi_axes_m = Vec3(0.016, 0.016, 0.016);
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
    thinned.hull.thin_cell_m = EstimateParams{}.hull.thin_cell_m;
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
  hull_only.method = VolumeMethod::kHull;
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
  const EstimateResult r = estimate_fruit(test::analytic_scan(scene));
  const MeshTopology t = analyze_topology(r.mesh_camera);
  EXPECT_TRUE(t.closed && t.oriented);
  // In the camera frame the mesh sits where the fruit is: around z = table - radius.
  Vec3 mean = Vec3::Zero();
  for (const Vec3& v : r.mesh_camera.vertices) mean += v;
  mean /= static_cast<double>(r.mesh_camera.num_vertices());
  EXPECT_NEAR(mean.z(), scene.table_z_m - scene.semi_axes_m.z(), 0.005);
  EXPECT_NEAR(signed_volume_m3(r.mesh_camera) * 1e6, r.features.volume_cm3, 1e-9);
}

TEST(Estimate, RefusesACloudWithoutFruit) {
  test::AnalyticScene scene;
  scene.semi_axes_m = Vec3(1e-4, 1e-4, 1e-4);  // far below a pixel: the camera sees only table
  EXPECT_THROW(estimate_fruit(test::analytic_scan(scene)), Error);
  EXPECT_THROW(volume_method_from_name("mirror-foo"), Error);
}

}  // namespace
}  // namespace fruitmesh
