#pragma once
/// \file
/// Weight models of paper 000 (Sec. IV-D and V): method1 M = k V (eq. 11) and method2
/// M = k1 V + k2 D (eq. 12), least squares without intercept as in the paper; the XXY and XYZ
/// size baselines, fitted with an intercept; and `rf`, a random forest (OpenCV ml RTrees) on
/// shape descriptors, the learning comparison of ref. [23].

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "fruitmesh/pipeline/features.hpp"

namespace fruitmesh {

enum class WeightModelKind { kMethod1, kMethod2, kXxy, kXyz, kRf };

/// "method1", "method2", "xxy", "xyz", "rf"; Error for another name.
WeightModelKind weight_model_kind_from_name(const std::string& name);
const char* weight_model_name(WeightModelKind kind);
/// Every kind, in the order the evaluation table lists them.
std::vector<WeightModelKind> all_weight_model_kinds();

struct RandomForestParams {
  int trees = 100;           ///< forest size: error settles well before 100 on 16 features
  int max_depth = 12;        ///< deep enough for a few hundred samples
  int min_sample_count = 3;  ///< leaves of at least 3 samples smooth the 21 views of a fruit
};

/// A fitted model: its kind, coefficients, and how it did on its calibration set.
struct WeightModel {
  WeightModelKind kind = WeightModelKind::kMethod2;
  std::vector<std::string> feature_names;  ///< what each coefficient multiplies
  std::vector<double> coefficients;        ///< g per feature unit (linear kinds)
  double intercept_g = 0;                  ///< xxy and xyz only
  std::string forest;                      ///< rf only: the OpenCV-serialised forest
  std::size_t calibration_samples = 0;
  double calibration_rmse_g = 0;
  double calibration_mean_abs_rel_error = 0;
  std::vector<double> calibration_residuals_g;  ///< predicted - true, per calibration sample
  /// What the model was fitted on, as the user named it (`calibrate --collection`: for example
  /// "tune: synthetic strawberries, seed 1, sr300"); empty when not given. A weight model only
  /// holds for data like its collection, so the file says which it was.
  std::string calibration_collection;
};

/// Fits a model to features and true masses (grams). Error when there are fewer samples than
/// the model has unknowns (rf: 10), when a mass is not positive, or when the design matrix is
/// rank deficient (for example every volume zero).
WeightModel fit_weight_model(WeightModelKind kind, const std::vector<FruitFeatures>& features,
                             const std::vector<double>& mass_g, const RandomForestParams& rf = {});

/// Predicts masses, grams. Error when a model needs features the input lacks.
std::vector<double> predict_weight_g(const WeightModel& model,
                                     const std::vector<FruitFeatures>& features);
double predict_weight_g(const WeightModel& model, const FruitFeatures& features);

/// Model files are JSON: kind, feature names, coefficients, units, calibration size and
/// residuals (docs/pipeline.md shows one).
std::string format_weight_model(const WeightModel& model);
WeightModel parse_weight_model(const std::string& json_text, const std::string& name);
void write_weight_model(const std::filesystem::path& path, const WeightModel& model);
WeightModel read_weight_model(const std::filesystem::path& path);

}  // namespace fruitmesh
