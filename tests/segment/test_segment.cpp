#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/segment/segment.hpp"
#include "segment/synthetic_scene.hpp"

namespace fruitmesh {
namespace {

// SR300-like depth noise: 1.6 mm at 0.45 m, so 0.5 mm at 0.25 m (sigma ~ z^2).
constexpr double kSr300NoiseAt045_m = 0.0016;

// The outlier filter may take a sphere's sparsest silhouette points (grazing rays), and the
// veil filter the samples seen more edge-on than 80 degrees, which this renderer keeps but a
// depth camera does not return: measured 2.0-3.6% together, allowed 5%.
constexpr double kMinFruitRecall = 0.95;

// Table points beyond +3 sigma: 0.135% for Gaussian noise; twice that allows for sampling.
constexpr double kMaxTailShare = 0.0027;

std::string error_of(const PointCloud& cloud, const SegmentParams& params = {}) {
  try {
    segment_fruit(cloud, params);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::size_t count_label(const test::Rendered& img, int label) {
  return static_cast<std::size_t>(std::count(img.labels.begin(), img.labels.end(), label));
}

TEST(SegmentFruit, FindsTheSphereFromQuarterToFortyFiveCentimetres) {
  for (double table_z : {0.25, 0.35, 0.45}) {
    test::Scene scene;
    scene.table = test::Table{Vec3::UnitZ(), table_z};
    scene.ellipsoids.push_back(test::sphere_on_table(0.015, table_z, 0.004, -0.003));
    const test::Rendered img = test::render(scene, {}, {kSr300NoiseAt045_m, 9});
    const SegmentResult r = segment_fruit(img.cloud);
    const std::size_t truth = count_label(img, 0);
    std::size_t wrong = 0;
    for (std::size_t i : r.fruit_indices) wrong += img.labels[i] != 0;
    EXPECT_EQ(wrong, 0u) << table_z;
    EXPECT_GE(static_cast<double>(r.points.fruit), kMinFruitRecall * static_cast<double>(truth))
        << table_z;
    EXPECT_EQ(r.points.input, img.cloud.size());
    EXPECT_EQ(r.points.fruit, r.fruit.size());
    // Every sphere point clears the margin, and so do the table's one-sided 3-sigma tails
    // (0.135% of its points); the filter and the clustering drop those scattered points.
    EXPECT_GE(r.points.above, truth);
    EXPECT_LE(static_cast<double>(r.points.above - truth),
              kMaxTailShare * static_cast<double>(r.points.plane));
    EXPECT_EQ(r.other_clusters, 0u);
    const std::string at = "_at_" + std::to_string(static_cast<int>(table_z * 100)) + "cm";
    RecordProperty("sphere_points" + at, static_cast<int>(truth));
    RecordProperty("fruit_points" + at, static_cast<int>(r.points.fruit));
    RecordProperty("above_points" + at, static_cast<int>(r.points.above));
    // The view is centred near the optical axis, so its median ray runs through the sphere:
    // the closest fruit point lies within one pixel pitch (~0.7 mm at 0.35 m) of it.
    EXPECT_LT(r.fruit_ray_distance_m, 0.0015);
    // A level table lies at one depth, where the band (3 sigma, growing as z^2 with depth) is
    // the plane's own 3 sigma; the noise moves each point's depth, so its sigma differs from
    // the plane's by the ~1% that the z^2 normalisation of the residuals changes them.
    constexpr double kBandRelTol = 0.01;
    const double three_sigma = std::max(3 * r.plane.sigma_m, 0.002);
    EXPECT_NEAR(r.margin_m, three_sigma, kBandRelTol * three_sigma);
    for (std::size_t j = 0; j < r.fruit.size(); ++j) {
      EXPECT_EQ(r.fruit.points[j], img.cloud.points[r.fruit_indices[j]]);
    }
  }
}

TEST(SegmentFruit, PicksTheObjectOnTheMedianViewingRay) {
  for (double side : {1.0, -1.0}) {
    test::Scene scene;
    scene.ellipsoids.push_back(test::sphere_on_table(0.015, 0.35, 0.01 * side, 0.0));
    scene.ellipsoids.push_back(test::sphere_on_table(0.02, 0.35, -0.04 * side, 0.01));
    const test::Rendered img = test::render(scene, {}, {kSr300NoiseAt045_m, 10});
    const SegmentResult r = segment_fruit(img.cloud);
    EXPECT_EQ(r.other_clusters, 1u);
    for (std::size_t i : r.fruit_indices) EXPECT_EQ(img.labels[i], 0);
    EXPECT_GT(r.points.above, r.points.fruit + count_label(img, 1) / 2);
  }
}

// A crop of the cloud moves its median viewing ray: the fruit is the object at the crop's
// centre, the largest one there, never the nearest to the optical axis.
TEST(SegmentFruit, ACropPicksTheObjectAtItsCentre) {
  test::Scene scene;
  scene.ellipsoids.push_back(test::sphere_on_table(0.02, 0.35, 0.0, 0.0));    // on the axis
  scene.ellipsoids.push_back(test::sphere_on_table(0.015, 0.35, 0.05, 0.0));  // to the right
  const test::Rendered img = test::render(scene, {}, {kSr300NoiseAt045_m, 14});
  // A crop centred on the right sphere that takes in a slice of the one on the axis.
  PointCloud crop;
  std::vector<int> labels;
  for (std::size_t i = 0; i < img.cloud.size(); ++i) {
    const Vec3& p = img.cloud.points[i];
    if (std::abs(p.x() / p.z() * 0.35 - 0.045) < 0.035 && std::abs(p.y() / p.z() * 0.35) < 0.03) {
      crop.points.push_back(p);
      labels.push_back(img.labels[i]);
    }
  }
  ASSERT_GT(std::count(labels.begin(), labels.end(), 0), 50);  // the slice is an object too
  const SegmentResult r = segment_fruit(crop);
  for (std::size_t i : r.fruit_indices) EXPECT_EQ(labels[i], 1);
  EXPECT_LT(r.fruit_ray_distance_m, 0.0015);
}

// A crop framing a fruit cuts its neighbours at its edges, never the fruit: a large neighbour
// cut by the crop's edge, whose part lies on the crop's median ray, is not taken for the fruit
// when an object lies wholly inside the crop.
TEST(SegmentFruit, ACropPrefersTheObjectItHoldsWhole) {
  test::Scene scene;
  scene.ellipsoids.push_back(test::sphere_on_table(0.012, 0.35, -0.03, 0.0));  // small, whole
  scene.ellipsoids.push_back(test::sphere_on_table(0.03, 0.35, 0.03, 0.0));    // large, cut
  const test::Rendered img = test::render(scene, {}, {kSr300NoiseAt045_m, 16});
  PointCloud crop;
  std::vector<int> labels;
  for (std::size_t i = 0; i < img.cloud.size(); ++i) {
    const Vec3& p = img.cloud.points[i];
    if (std::abs(p.x() / p.z() * 0.35) < 0.045 && std::abs(p.y() / p.z() * 0.35) < 0.04) {
      crop.points.push_back(p);
      labels.push_back(img.labels[i]);
    }
  }
  // The large sphere's part in the crop outnumbers the small one: by size alone it would win.
  ASSERT_GT(std::count(labels.begin(), labels.end(), 1),
            std::count(labels.begin(), labels.end(), 0));
  const SegmentResult r = segment_fruit(crop);
  ASSERT_GT(r.fruit_indices.size(), 0u);
  for (std::size_t i : r.fruit_indices) EXPECT_EQ(labels[i], 0);
}

// With nothing under it the cloud may be the fruit alone, at every side of its own image: a
// small object in front of it (a leaf) is not preferred for lying inside.
TEST(SegmentFruit, WithNoTableTheFruitAtEverySideIsStillTheFruit) {
  test::Scene scene;
  scene.table.reset();
  test::Ellipsoid fruit, leaf;
  fruit.centre = Vec3(0, 0, 0.35);
  fruit.semi_m = Vec3::Constant(0.02);
  leaf.centre = Vec3(0.006, 0.0, 0.31);  // 16 mm in front of the fruit's face, apart from it
  leaf.semi_m = Vec3(0.005, 0.005, 0.002);
  scene.ellipsoids = {fruit, leaf};
  const test::Rendered img = test::render(scene, {}, {kSr300NoiseAt045_m, 17});
  ASSERT_GT(std::count(img.labels.begin(), img.labels.end(), 1), 50);  // the leaf is an object
  SegmentParams none;
  none.support = Support::kNone;
  const SegmentResult r = segment_fruit(img.cloud, none);
  ASSERT_GT(r.fruit_indices.size(), 0u);
  for (std::size_t i : r.fruit_indices) EXPECT_EQ(img.labels[i], 0);
}

TEST(SegmentFruit, ARegionOrAMaskChoosesTheObject) {
  test::Scene scene;
  scene.ellipsoids.push_back(test::sphere_on_table(0.015, 0.35, 0.0, 0.0));
  scene.ellipsoids.push_back(test::sphere_on_table(0.015, 0.35, -0.04, 0.0));
  const test::Rendered img = test::render(scene, {}, {kSr300NoiseAt045_m, 15});
  // A region over the left sphere's right half: the whole left sphere is the fruit.
  ObjectChoice region;
  region.eligible.resize(img.cloud.size());
  std::size_t in_region = 0;
  for (std::size_t i = 0; i < img.cloud.size(); ++i) {
    const Vec3& p = img.cloud.points[i];
    region.eligible[i] = p.x() / p.z() * 0.35 > -0.04 && p.x() / p.z() * 0.35 < -0.02;
    in_region += img.labels[i] == 1 && region.eligible[i];
  }
  const SegmentResult whole = segment_fruit(img.cloud, {}, region);
  for (std::size_t i : whole.fruit_indices) EXPECT_EQ(img.labels[i], 1);
  EXPECT_GT(whole.points.fruit, in_region + in_region / 2);  // the half outside came too
  EXPECT_EQ(whole.other_points.size(), whole.other_clusters);
  // The same pixels as a mask: only the points inside it.
  ObjectChoice mask = region;
  mask.only_eligible_points = true;
  const SegmentResult part = segment_fruit(img.cloud, {}, mask);
  for (std::size_t i : part.fruit_indices) EXPECT_TRUE(region.eligible[i] && img.labels[i] == 1);
  // A region on bare table holds no object.
  ObjectChoice empty;
  empty.eligible.assign(img.cloud.size(), 0);
  EXPECT_THROW(segment_fruit(img.cloud, {}, empty), Error);
  ObjectChoice wrong_size;
  wrong_size.eligible.assign(3, 1);
  EXPECT_THROW(segment_fruit(img.cloud, {}, wrong_size), Error);
}

TEST(SegmentObjects, EveryObjectLargestFirst) {
  test::Scene scene;
  scene.ellipsoids.push_back(test::sphere_on_table(0.012, 0.35, 0.03, 0.0));
  scene.ellipsoids.push_back(test::sphere_on_table(0.018, 0.35, -0.03, 0.0));
  const test::Rendered img = test::render(scene, {}, {kSr300NoiseAt045_m, 16});
  const std::vector<SegmentResult> objects = segment_objects(img.cloud);
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_GT(objects[0].points.fruit, objects[1].points.fruit);
  for (int o = 0; o < 2; ++o) {
    for (std::size_t i : objects[o].fruit_indices) EXPECT_EQ(img.labels[i], 1 - o);
    EXPECT_EQ(objects[o].fruit_neighbors.size(), objects[o].fruit.size());
  }
}

// The fruit's planes come partly from the veil filter's fits over the statistical filter's
// survivors; each must be, to the bit, the plane fitted over the fruit's own neighbour rows.
TEST(SegmentFruit, FruitPlanesAreTheFitsOverTheFruitsOwnNeighbours) {
  test::Scene scene;
  scene.ellipsoids.push_back(test::sphere_on_table(0.015, 0.35, 0.005, 0.0));
  scene.ellipsoids.push_back(test::sphere_on_table(0.012, 0.35, -0.03, 0.01));
  const test::Rendered img = test::render(scene, {}, {kSr300NoiseAt045_m, 12});
  const SegmentParams params;
  const SegmentResult r = segment_fruit(img.cloud, params);
  ASSERT_EQ(r.fruit_planes.size(), r.fruit.size());
  const std::vector<LocalPlane> fresh =
      fit_local_planes(r.fruit.points, r.fruit_neighbors, params.veil.k);
  for (std::size_t f = 0; f < fresh.size(); ++f) {
    EXPECT_EQ(r.fruit_planes[f].mean, fresh[f].mean) << f;
    EXPECT_EQ(r.fruit_planes[f].normal, fresh[f].normal) << f;
    EXPECT_EQ(r.fruit_planes[f].planar, fresh[f].planar) << f;
  }
  SegmentParams no_veil;
  no_veil.veil.max_incidence_deg = 90;
  EXPECT_TRUE(segment_fruit(img.cloud, no_veil).fruit_planes.empty());
}

TEST(SegmentFruit, CarriesColoursOver) {
  test::Scene scene;
  scene.ellipsoids.push_back(test::sphere_on_table(0.015, 0.35));
  test::Rendered img = test::render(scene);
  for (int label : img.labels) {
    img.cloud.colors.push_back(label == 0 ? Rgb8{200, 20, 30} : Rgb8{90, 90, 90});
  }
  const SegmentResult r = segment_fruit(img.cloud);
  ASSERT_EQ(r.fruit.colors.size(), r.fruit.size());
  for (const Rgb8& c : r.fruit.colors) EXPECT_EQ(c, (Rgb8{200, 20, 30}));
}

TEST(SegmentFruitErrors, NoPlane) {
  test::Scene scene;
  scene.table.reset();
  scene.ellipsoids.push_back(test::sphere_on_table(0.015, 0.35));
  const test::Rendered img = test::render(scene, {}, {kSr300NoiseAt045_m, 11});
  SegmentParams table;
  table.support = Support::kTable;
  const std::string what = error_of(img.cloud, table);
  EXPECT_EQ(what.rfind("segmentation: no placement plane", 0), 0u) << what;
  EXPECT_EQ(what.find('\n'), std::string::npos);
  // Without a table to insist on, the sphere is the object and every point a candidate.
  for (Support support : {Support::kAuto, Support::kNone}) {
    SegmentParams params;
    params.support = support;
    const SegmentResult r = segment_fruit(img.cloud, params);
    EXPECT_FALSE(r.on_table);
    EXPECT_EQ(r.points.plane, 0u);
    EXPECT_EQ(r.points.above, img.cloud.size());
    EXPECT_GE(static_cast<double>(r.points.fruit),
              kMinFruitRecall * static_cast<double>(img.cloud.size()));
  }
  EXPECT_THROW(support_from_name("floor"), Error);
}

// A tight crop of a hanging fruit whose face toward the camera is flat (a sphere cut by a plane
// across the view): RANSAC finds the face, but the rest of the fruit lies behind it, which a
// table would hide, so auto takes no table.
TEST(SegmentFruit, AutoTakesNoTableForAPlaneOnTheFruit) {
  test::Scene scene;
  scene.table.reset();
  scene.ellipsoids.push_back(test::sphere_on_table(0.02, 0.37));  // centre at z = 0.35
  const test::Rendered img = test::render(scene, {}, {kSr300NoiseAt045_m, 17});
  PointCloud cut;  // the front 6 mm flattened onto the plane z = 0.336
  for (Vec3 p : img.cloud.points) {
    if (p.z() < 0.336) p *= 0.336 / p.z();
    cut.points.push_back(p);
  }
  SegmentParams table;
  table.support = Support::kTable;
  EXPECT_THROW(segment_fruit(cut, table), Error);  // nothing in front of the "table"
  const SegmentResult r = segment_fruit(cut);
  EXPECT_FALSE(r.on_table);
  EXPECT_GE(static_cast<double>(r.points.fruit), kMinFruitRecall * static_cast<double>(cut.size()));
}

// A sphere on a table seen from far off through a tight crop: the table ring is too narrow for
// its noise to pass fit_plane's flatness test, yet as flat as that noise, so auto refuses it as
// a table it cannot fit rather than measure table and fruit together as one hanging object.
TEST(SegmentFruitErrors, AutoRefusesATableTooNoisyToFit) {
  test::Scene scene;
  scene.ellipsoids.push_back(test::sphere_on_table(0.012, 0.6));
  test::Camera tight;  // 12 mm of table around the sphere at 0.6 m
  tight.u0 = 319 - 19;
  tight.u1 = 319 + 20;
  tight.v0 = 239 - 19;
  tight.v1 = 239 + 20;
  const test::Rendered img = test::render(scene, tight, {0.0045, 18});  // 2.7 mm at 0.6 m
  const std::string what = error_of(img.cloud);
  EXPECT_NE(what.find("as flat as its noise"), std::string::npos) << what;
  SegmentParams none;
  none.support = Support::kNone;
  EXPECT_FALSE(segment_fruit(img.cloud, none).on_table);  // measured anyway when asked
}

TEST(SegmentFruitErrors, PlaneOnly) {
  // Noise-free: nothing at all above the plane. Noisy: only the scattered 3-sigma tail.
  for (double noise : {0.0, kSr300NoiseAt045_m}) {
    const std::string what = error_of(test::render({}, {}, {noise, 12}).cloud);
    EXPECT_EQ(what.rfind("segmentation: no points above the placement plane", 0), 0u) << what;
  }
}

TEST(SegmentFruitErrors, TooFewFruitPoints) {
  // A 2.5 mm bead at 0.35 m covers ~25 pixels.
  test::Scene scene;
  scene.ellipsoids.push_back(test::sphere_on_table(0.0025, 0.35));
  const std::string what = error_of(test::render(scene, {}, {kSr300NoiseAt045_m, 13}).cloud);
  EXPECT_EQ(what.rfind("segmentation: too few fruit points", 0), 0u) << what;
}

TEST(SelectPoints, KeepsAttributesAndRejectsBadIndices) {
  PointCloud cloud;
  cloud.points = {Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(2, 0, 1)};
  cloud.normals = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  const PointCloud sub = select_points(cloud, {2, 0});
  ASSERT_EQ(sub.size(), 2u);
  EXPECT_EQ(sub.points[0], Vec3(2, 0, 1));
  EXPECT_EQ(sub.normals[1], Vec3::UnitX());
  EXPECT_TRUE(sub.colors.empty());
  EXPECT_THROW(select_points(cloud, {3}), Error);
}

}  // namespace
}  // namespace fruitmesh
