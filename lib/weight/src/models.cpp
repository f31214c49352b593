#include "fruitmesh/weight/models.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <string>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"

namespace fruitmesh {
namespace {

constexpr double kMetresToCm = 100.0;

struct KindInfo {
  WeightModelKind kind;
  const char* name;
};
constexpr KindInfo kKinds[] = {{WeightModelKind::kMethod1, "method1"},
                               {WeightModelKind::kMethod2, "method2"},
                               {WeightModelKind::kXxy, "xxy"},
                               {WeightModelKind::kXyz, "xyz"},
                               {WeightModelKind::kRf, "rf"}};

bool has_intercept(WeightModelKind kind) {
  return kind == WeightModelKind::kXxy || kind == WeightModelKind::kXyz;
}

std::vector<std::string> linear_feature_names(WeightModelKind kind) {
  switch (kind) {
    case WeightModelKind::kMethod1:
      return {"volume_cm3"};
    case WeightModelKind::kMethod2:
      return {"volume_cm3", "depth_m"};
    case WeightModelKind::kXxy:
      return {"aabb_x_cm^2*aabb_y_cm"};
    case WeightModelKind::kXyz:
      return {"aabb_x_cm*aabb_y_cm*height_cm"};
    case WeightModelKind::kRf:
      break;
  }
  return {};
}

/// The regressors of a linear kind for one sample, in the order of linear_feature_names.
std::vector<double> linear_features(WeightModelKind kind, const FruitFeatures& f) {
  const double x = f.aabb_x_m * kMetresToCm, y = f.aabb_y_m * kMetresToCm;
  switch (kind) {
    case WeightModelKind::kMethod1:
      return {f.volume_cm3};  // eq. 11
    case WeightModelKind::kMethod2:
      return {f.volume_cm3, f.depth_m};  // eq. 12
    case WeightModelKind::kXxy:
      return {x * x * y};  // Sec. V, XXY
    case WeightModelKind::kXyz:
      return {x * y * f.height_m * kMetresToCm};  // Sec. V, XYZ
    case WeightModelKind::kRf:
      break;
  }
  return {};
}

cv::Mat shape_matrix(const std::vector<FruitFeatures>& features) {
  const int columns = static_cast<int>(shape_descriptor_names().size());
  cv::Mat samples(static_cast<int>(features.size()), columns, CV_32F);
  for (int i = 0; i < samples.rows; ++i) {
    const auto& shape = features[static_cast<std::size_t>(i)].shape;
    if (static_cast<int>(shape.size()) != columns) {
      throw Error("rf model needs " + std::to_string(columns) +
                  " shape descriptors per sample, got " + std::to_string(shape.size()));
    }
    for (int j = 0; j < columns; ++j)
      samples.at<float>(i, j) = static_cast<float>(shape[static_cast<std::size_t>(j)]);
  }
  return samples;
}

cv::Ptr<cv::ml::RTrees> load_forest(const WeightModel& model) {
  try {
    cv::Ptr<cv::ml::RTrees> forest = cv::Algorithm::loadFromString<cv::ml::RTrees>(model.forest);
    if (forest && forest->isTrained()) return forest;
  } catch (const cv::Exception&) {
  }
  throw Error("rf model holds no readable forest");
}

void record_calibration(WeightModel& model, const std::vector<FruitFeatures>& features,
                        const std::vector<double>& mass_g) {
  const std::vector<double> predicted = predict_weight_g(model, features);
  model.calibration_samples = features.size();
  double squares = 0, relative = 0;
  model.calibration_residuals_g.clear();
  for (std::size_t i = 0; i < features.size(); ++i) {
    const double residual = predicted[i] - mass_g[i];
    model.calibration_residuals_g.push_back(residual);
    squares += residual * residual;
    relative += std::abs(residual) / mass_g[i];
  }
  model.calibration_rmse_g = std::sqrt(squares / static_cast<double>(features.size()));
  model.calibration_mean_abs_rel_error = relative / static_cast<double>(features.size());
}

}  // namespace

WeightModelKind weight_model_kind_from_name(const std::string& name) {
  for (const KindInfo& k : kKinds) {
    if (name == k.name) return k.kind;
  }
  throw Error("unknown weight model '" + name + "' (expected method1, method2, xxy, xyz or rf)");
}

const char* weight_model_name(WeightModelKind kind) {
  for (const KindInfo& k : kKinds) {
    if (k.kind == kind) return k.name;
  }
  return "?";
}

std::vector<WeightModelKind> all_weight_model_kinds() {
  std::vector<WeightModelKind> kinds;
  for (const KindInfo& k : kKinds) kinds.push_back(k.kind);
  return kinds;
}

WeightModel fit_weight_model(WeightModelKind kind, const std::vector<FruitFeatures>& features,
                             const std::vector<double>& mass_g, const RandomForestParams& rf) {
  if (features.size() != mass_g.size())
    throw Error("weight fit: features and masses differ in count");
  for (double m : mass_g) {
    if (!(m > 0) || !std::isfinite(m))
      throw Error("weight fit: every mass must be positive and finite");
  }
  WeightModel model;
  model.kind = kind;
  if (kind == WeightModelKind::kRf) {
    constexpr std::size_t kMinForestSamples = 10;
    if (features.size() < kMinForestSamples) {
      throw Error("rf model needs at least 10 calibration samples, got " +
                  std::to_string(features.size()));
    }
    for (const char* name : shape_descriptor_names()) model.feature_names.emplace_back(name);
    cv::Mat samples = shape_matrix(features);
    cv::Mat responses(samples.rows, 1, CV_32F);
    for (int i = 0; i < samples.rows; ++i)
      responses.at<float>(i) = static_cast<float>(mass_g[static_cast<std::size_t>(i)]);
    cv::Ptr<cv::ml::RTrees> forest = cv::ml::RTrees::create();
    forest->setMaxDepth(rf.max_depth);
    forest->setMinSampleCount(rf.min_sample_count);
    forest->setRegressionAccuracy(0);
    forest->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, rf.trees, 0));
    forest->train(samples, cv::ml::ROW_SAMPLE, responses);
    cv::FileStorage storage(".json", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    storage << "forest"
            << "{";
    forest->write(storage);
    storage << "}";
    model.forest = storage.releaseAndGetString();
    // Re-read what was written, so a model that cannot be loaded fails here and not later.
    load_forest(model);
  } else {
    model.feature_names = linear_feature_names(kind);
    const bool intercept = has_intercept(kind);
    const std::size_t unknowns = model.feature_names.size() + (intercept ? 1 : 0);
    if (features.size() < unknowns) {
      throw Error(std::string(weight_model_name(kind)) + " model needs at least " +
                  std::to_string(unknowns) + " calibration samples");
    }
    Eigen::MatrixXd design(features.size(), unknowns);
    Eigen::VectorXd target(features.size());
    for (std::size_t i = 0; i < features.size(); ++i) {
      const std::vector<double> x = linear_features(kind, features[i]);
      for (std::size_t j = 0; j < x.size(); ++j) design(i, j) = x[j];
      if (intercept) design(i, unknowns - 1) = 1.0;
      target(i) = mass_g[i];
    }
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
    if (qr.rank() < static_cast<Eigen::Index>(unknowns)) {
      throw Error(std::string(weight_model_name(kind)) +
                  " fit is degenerate: the calibration features do not vary independently");
    }
    const Eigen::VectorXd solution = qr.solve(target);
    model.coefficients.assign(solution.data(), solution.data() + model.feature_names.size());
    if (intercept) model.intercept_g = solution(static_cast<Eigen::Index>(unknowns - 1));
  }
  record_calibration(model, features, mass_g);
  return model;
}

std::vector<double> predict_weight_g(const WeightModel& model,
                                     const std::vector<FruitFeatures>& features) {
  std::vector<double> mass(features.size());
  if (features.empty()) return mass;
  if (model.kind == WeightModelKind::kRf) {
    const cv::Ptr<cv::ml::RTrees> forest = load_forest(model);
    const cv::Mat samples = shape_matrix(features);
    cv::Mat out;
    forest->predict(samples, out);
    for (int i = 0; i < samples.rows; ++i) mass[static_cast<std::size_t>(i)] = out.at<float>(i);
    return mass;
  }
  if (model.coefficients.size() != linear_feature_names(model.kind).size()) {
    throw Error(std::string(weight_model_name(model.kind)) +
                " model has the wrong number of coefficients");
  }
  for (std::size_t i = 0; i < features.size(); ++i) {
    const std::vector<double> x = linear_features(model.kind, features[i]);
    double m = model.intercept_g;
    for (std::size_t j = 0; j < x.size(); ++j) m += model.coefficients[j] * x[j];
    mass[i] = m;
  }
  return mass;
}

double predict_weight_g(const WeightModel& model, const FruitFeatures& features) {
  return predict_weight_g(model, std::vector<FruitFeatures>{features}).front();
}

std::string format_weight_model(const WeightModel& model) {
  nlohmann::ordered_json j;
  j["format"] = "fruitmesh-weight-model";
  j["version"] = 1;
  j["kind"] = weight_model_name(model.kind);
  j["features"] = model.feature_names;
  if (model.kind == WeightModelKind::kRf) {
    j["forest"] = model.forest;
  } else {
    j["coefficients"] = model.coefficients;
    j["intercept_g"] = model.intercept_g;
  }
  j["units"] = {{"mass", "g"}, {"volume", "cm^3"}, {"length", "m unless the name says cm"}};
  j["calibration"] = {{"samples", model.calibration_samples},
                      {"rmse_g", model.calibration_rmse_g},
                      {"mean_abs_rel_error", model.calibration_mean_abs_rel_error},
                      {"residuals_g", model.calibration_residuals_g},
                      {"collection", model.calibration_collection}};
  return j.dump(2) + "\n";
}

WeightModel parse_weight_model(const std::string& json_text, const std::string& name) {
  const nlohmann::json j = nlohmann::json::parse(json_text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw Error(name + ": not a JSON object");
  if (j.value("format", "") != "fruitmesh-weight-model")
    throw Error(name + ": not a fruitmesh weight model");
  WeightModel model;
  try {
    model.kind = weight_model_kind_from_name(j.at("kind").get<std::string>());
    model.feature_names = j.at("features").get<std::vector<std::string>>();
    if (model.kind == WeightModelKind::kRf) {
      model.forest = j.at("forest").get<std::string>();
      load_forest(model);
    } else {
      model.coefficients = j.at("coefficients").get<std::vector<double>>();
      model.intercept_g = j.at("intercept_g").get<double>();
      if (model.coefficients.size() != linear_feature_names(model.kind).size()) {
        throw Error("wrong number of coefficients");
      }
    }
    const auto& calibration = j.at("calibration");
    model.calibration_samples = calibration.at("samples").get<std::size_t>();
    model.calibration_rmse_g = calibration.at("rmse_g").get<double>();
    model.calibration_mean_abs_rel_error = calibration.at("mean_abs_rel_error").get<double>();
    model.calibration_residuals_g = calibration.at("residuals_g").get<std::vector<double>>();
    model.calibration_collection = calibration.value("collection", std::string());
  } catch (const nlohmann::json::exception& e) {
    throw Error(name + ": malformed weight model (" + e.what() + ")");
  } catch (const Error& e) {
    throw Error(name + ": " + e.what());
  }
  return model;
}

void write_weight_model(const std::filesystem::path& path, const WeightModel& model) {
  write_file_atomically(path, format_weight_model(model));
}

WeightModel read_weight_model(const std::filesystem::path& path) {
  const MappedFile file(path);
  return parse_weight_model(std::string(file.bytes()), path.string());
}

}  // namespace fruitmesh
