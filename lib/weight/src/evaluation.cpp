#include "fruitmesh/weight/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh {

double pcw(const std::vector<double>& predicted_g, const std::vector<double>& true_g,
           double tolerance) {
  if (predicted_g.size() != true_g.size() || true_g.empty()) {
    throw Error("PCW needs as many predictions as true weights, and at least one");
  }
  std::size_t within = 0;
  for (std::size_t i = 0; i < true_g.size(); ++i) {
    within += std::abs(predicted_g[i] - true_g[i]) <= tolerance * true_g[i];
  }
  return static_cast<double>(within) / static_cast<double>(true_g.size());
}

ErrorStats relative_error_stats(const std::vector<double>& estimate,
                                const std::vector<double>& truth) {
  if (estimate.size() != truth.size()) {
    throw Error("error statistics need as many estimates as true values");
  }
  ErrorStats stats;
  double sum = 0, squares = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (!(truth[i] > 0.0 && std::isfinite(truth[i]))) continue;
    const double e = estimate[i] / truth[i] - 1.0;
    sum += e;
    squares += e * e;
    ++stats.samples;
  }
  if (stats.samples == 0) return stats;
  const double n = static_cast<double>(stats.samples);
  stats.mean = sum / n;
  stats.sd = std::sqrt(std::max(0.0, squares / n - stats.mean * stats.mean));
  return stats;
}

SplitKind split_kind_from_name(const std::string& name) {
  if (name == "alternate") return SplitKind::kAlternate;
  if (name == "fruit") return SplitKind::kFruit;
  throw Error("unknown split '" + name + "' (expected alternate or fruit)");
}

Split split_samples(SplitKind kind, const std::vector<std::string>& fruit_ids) {
  Split split;
  if (kind == SplitKind::kAlternate) {
    for (std::size_t i = 0; i < fruit_ids.size(); ++i)
      (i % 2 == 0 ? split.fit : split.test).push_back(i);
  } else {
    std::map<std::string, std::size_t> order;  // fruit id -> rank of first appearance
    for (std::size_t i = 0; i < fruit_ids.size(); ++i) {
      if (fruit_ids[i].empty()) throw Error("the fruit split needs a fruit_id for every sample");
      const std::size_t rank = order.emplace(fruit_ids[i], order.size()).first->second;
      (rank % 2 == 0 ? split.fit : split.test).push_back(i);
    }
  }
  if (split.fit.empty() || split.test.empty()) {
    throw Error(kind == SplitKind::kFruit ? "the fruit split needs at least two fruits"
                                          : "the split needs at least two samples");
  }
  return split;
}

ModelEvaluation evaluate_model(WeightModelKind kind, const CalibrationSet& samples,
                               const Split& split, const RandomForestParams& rf) {
  const auto pick = [&](const std::vector<std::size_t>& indices, std::vector<FruitFeatures>& f,
                        std::vector<double>& m) {
    for (std::size_t i : indices) {
      if (i >= samples.features.size()) throw Error("split index outside the calibration set");
      f.push_back(samples.features[i]);
      m.push_back(samples.mass_g[i]);
    }
  };
  std::vector<FruitFeatures> fit_features, test_features;
  std::vector<double> fit_mass, test_mass;
  pick(split.fit, fit_features, fit_mass);
  pick(split.test, test_features, test_mass);

  ModelEvaluation evaluation;
  evaluation.model = fit_weight_model(kind, fit_features, fit_mass, rf);
  evaluation.test = split.test;
  evaluation.predicted_g = predict_weight_g(evaluation.model, test_features);
  for (double tolerance : kPcwTolerances) {
    evaluation.pcw.push_back(pcw(evaluation.predicted_g, test_mass, tolerance));
  }
  double squares = 0, relative = 0;
  for (std::size_t i = 0; i < test_mass.size(); ++i) {
    const double residual = evaluation.predicted_g[i] - test_mass[i];
    squares += residual * residual;
    relative += std::abs(residual) / test_mass[i];
  }
  evaluation.rmse_g = std::sqrt(squares / static_cast<double>(test_mass.size()));
  evaluation.mean_abs_rel_error = relative / static_cast<double>(test_mass.size());
  evaluation.weight_error = relative_error_stats(evaluation.predicted_g, test_mass);
  return evaluation;
}

}  // namespace fruitmesh
