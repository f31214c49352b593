// Weight models, PCW, splits, CSV and model files against values known by construction.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fruitmesh/core/dataset.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/weight/evaluation.hpp"
#include "fruitmesh/weight/models.hpp"
#include "test_support.hpp"

namespace fruitmesh {
namespace {

/// Samples whose features vary independently, with random shape descriptors.
std::vector<FruitFeatures> sample_features(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<FruitFeatures> features(n);
  for (FruitFeatures& f : features) {
    f.volume_cm3 = 10 + 10 * u(rng);
    f.depth_m = 0.25 + 0.2 * u(rng);
    f.aabb_x_m = 0.025 + 0.01 * u(rng);
    f.aabb_y_m = 0.03 + 0.015 * u(rng);
    f.aabb_z_m = 0.015 + 0.005 * u(rng);
    f.height_m = f.aabb_z_m + 0.01 * u(rng);
    for (std::size_t k = 0; k < shape_descriptor_names().size(); ++k) f.shape.push_back(u(rng));
  }
  return features;
}

// Exact linear data: least squares recovers the coefficients to rounding (a few 1e-15 of the
// values, far inside 1e-9).
constexpr double kExactFitRelTol = 1e-9;

TEST(WeightModels, LinearKindsRecoverExactCoefficients) {
  const auto features = sample_features(40, 1);
  std::vector<double> m1, m2, xxy, xyz;
  for (const FruitFeatures& f : features) {
    m1.push_back(0.97 * f.volume_cm3);                    // eq. 11, k = 0.97
    m2.push_back(0.93 * f.volume_cm3 + 4.0 * f.depth_m);  // eq. 12
    xxy.push_back(0.4 * std::pow(f.aabb_x_m * 100, 2) * f.aabb_y_m * 100 + 1.5);
    xyz.push_back(0.5 * f.aabb_x_m * f.aabb_y_m * f.height_m * 1e6 - 0.5);
  }
  const WeightModel a = fit_weight_model(WeightModelKind::kMethod1, features, m1);
  EXPECT_NEAR(a.coefficients[0], 0.97, 0.97 * kExactFitRelTol);
  EXPECT_NEAR(a.calibration_rmse_g, 0, 1e-9);
  const WeightModel b = fit_weight_model(WeightModelKind::kMethod2, features, m2);
  EXPECT_NEAR(b.coefficients[0], 0.93, 0.93 * kExactFitRelTol);
  EXPECT_NEAR(b.coefficients[1], 4.0, 4.0 * kExactFitRelTol);
  EXPECT_EQ(b.intercept_g, 0.0);  // the paper's models have no intercept
  const WeightModel c = fit_weight_model(WeightModelKind::kXxy, features, xxy);
  EXPECT_NEAR(c.coefficients[0], 0.4, 0.4 * kExactFitRelTol);
  EXPECT_NEAR(c.intercept_g, 1.5, 1.5 * kExactFitRelTol);
  const WeightModel d = fit_weight_model(WeightModelKind::kXyz, features, xyz);
  EXPECT_NEAR(d.coefficients[0], 0.5, 0.5 * kExactFitRelTol);
  EXPECT_NEAR(d.intercept_g, -0.5, 0.5 * kExactFitRelTol);
  EXPECT_NEAR(predict_weight_g(b, features[3]), m2[3], m2[3] * kExactFitRelTol);
}

TEST(WeightModels, RandomForestLearnsASmoothFunctionAndSurvivesItsFile) {
  const auto features = sample_features(300, 2);
  std::vector<double> mass;
  for (const FruitFeatures& f : features) mass.push_back(10 + 8 * f.shape[0] + 4 * f.shape[3]);
  const WeightModel forest = fit_weight_model(WeightModelKind::kRf, features, mass);
  // A forest of depth 12 on 300 samples of a two-feature linear function: in-sample mean
  // relative error well under 5% (its leaves average a few neighbours).
  EXPECT_LT(forest.calibration_mean_abs_rel_error, 0.05);
  test::TempDir dir;
  write_weight_model(dir / "rf.json", forest);
  const WeightModel back = read_weight_model(dir / "rf.json");
  EXPECT_EQ(predict_weight_g(back, features), predict_weight_g(forest, features));
}

TEST(WeightModels, RefuseDegenerateAndTooSmallCalibrationSets) {
  auto features = sample_features(5, 3);
  for (FruitFeatures& f : features) f.volume_cm3 = 0;
  EXPECT_THROW(fit_weight_model(WeightModelKind::kMethod1, features, {1, 2, 3, 4, 5}), Error);
  EXPECT_THROW(fit_weight_model(WeightModelKind::kRf, sample_features(5, 4), {1, 2, 3, 4, 5}),
               Error);
  EXPECT_THROW(fit_weight_model(WeightModelKind::kMethod2, sample_features(3, 5), {1, -2, 3}),
               Error);
  EXPECT_THROW(weight_model_kind_from_name("linear"), Error);
}

TEST(WeightModels, ModelFilesRoundTripAndBadFilesAreRefused) {
  const auto features = sample_features(20, 6);
  std::vector<double> mass;
  for (const FruitFeatures& f : features) mass.push_back(f.volume_cm3);
  const WeightModel model = fit_weight_model(WeightModelKind::kMethod2, features, mass);
  const WeightModel back = parse_weight_model(format_weight_model(model), "m.json");
  EXPECT_EQ(back.coefficients, model.coefficients);
  EXPECT_EQ(back.calibration_samples, 20u);
  EXPECT_THROW(parse_weight_model("{}", "empty.json"), Error);
  EXPECT_THROW(parse_weight_model("[1, 2]", "array.json"), Error);
  EXPECT_THROW(parse_weight_model(R"({"format": "fruitmesh-weight-model", "kind": "method2"})",
                                  "short.json"),
               Error);
}

TEST(Pcw, CountsSamplesWithinTolerance) {
  const std::vector<double> truth = {10, 10, 10, 10};
  const std::vector<double> predicted = {10.4, 9.0, 11.5, 10.0};  // errors 4%, 10%, 15%, 0%
  EXPECT_DOUBLE_EQ(pcw(predicted, truth, 0.05), 0.5);
  EXPECT_DOUBLE_EQ(pcw(predicted, truth, 0.10), 0.75);
  EXPECT_DOUBLE_EQ(pcw(predicted, truth, 0.15), 1.0);
  EXPECT_THROW(pcw({}, {}, 0.1), Error);
}

TEST(Split, FruitSplitKeepsEveryFruitInOneHalf) {
  std::vector<std::string> ids;
  for (int fruit = 0; fruit < 6; ++fruit) {
    for (int view = 0; view < 21; ++view) ids.push_back("f" + std::to_string(fruit));
  }
  const Split split = split_samples(SplitKind::kFruit, ids);
  EXPECT_EQ(split.fit.size(), 63u);
  EXPECT_EQ(split.test.size(), 63u);
  for (std::size_t i : split.fit) {
    for (std::size_t j : split.test) ASSERT_NE(ids[i], ids[j]);
  }
  const Split alternate = split_samples(SplitKind::kAlternate, ids);
  EXPECT_EQ(alternate.fit.front(), 0u);
  EXPECT_EQ(alternate.test.front(), 1u);
  EXPECT_THROW(split_samples(SplitKind::kFruit, std::vector<std::string>(10, "one")), Error);
}

TEST(Csv, QuotedFieldsRoundTrip) {
  CsvTable table;
  table.header = {"file", "error"};
  table.rows = {{"a.ply", "plain"}, {"b,c.ply", "said \"no\", then\nstopped"}};
  const CsvTable back = parse_csv(format_csv(table), "t.csv");
  EXPECT_EQ(back.header, table.header);
  EXPECT_EQ(back.rows, table.rows);
  EXPECT_THROW(parse_csv("a,b\n1\n", "short.csv"), Error);
  EXPECT_THROW(parse_csv("a\n\"open\n", "open.csv"), Error);
}

TEST(Manifest, ResolvesFilesAndRefusesBadRows) {
  test::TempDir dir;
  test::write_text(dir / "m.csv", "file,mass_g,fruit_id\nclouds/a.ply,12.5,f1\n");
  const Manifest manifest = read_manifest(dir / "m.csv");
  ASSERT_EQ(manifest.rows.size(), 1u);
  EXPECT_EQ(manifest.rows[0].file, dir / "clouds/a.ply");
  EXPECT_EQ(manifest.rows[0].mass_g, 12.5);
  test::write_text(dir / "bad.csv", "file,mass_g\na.ply,heavy\n");
  EXPECT_THROW(read_manifest(dir / "bad.csv"), Error);
  test::write_text(dir / "nomass.csv", "file\na.ply\n");
  EXPECT_THROW(read_manifest(dir / "nomass.csv"), Error);
}

}  // namespace
}  // namespace fruitmesh
