// fruitmesh evaluate MANIFEST.csv --method NAME --model KIND [--split fruit|alternate]: the
// protocol of paper 000 Sec. V: estimate every sample, fit on one half, print PCW on the other.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "fruitmesh/pipeline/batch.hpp"
#include "fruitmesh/weight/calibration.hpp"
#include "fruitmesh/weight/evaluation.hpp"

namespace fruitmesh::cli {
namespace {

struct EvaluateOptions {
  std::string manifest;
  PipelineOptions pipeline;
  std::string model = "all";
  std::string split = "fruit";
  std::string predictions_out;
  int jobs = 1;
  bool json = false;
};

std::string tolerance_key(double tolerance) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "%.2f", tolerance);
  return buffer;
}

void run_evaluate(const EvaluateOptions& o) {
  BatchParams params;
  params.estimate = estimate_params(o.pipeline);
  params.jobs = o.jobs;
  const SplitKind split_kind = split_kind_from_name(o.split);
  std::vector<WeightModelKind> kinds = o.model == "all"
                                           ? all_weight_model_kinds()
                                           : std::vector{weight_model_kind_from_name(o.model)};
  const Manifest manifest = read_manifest(o.manifest);
  std::vector<std::filesystem::path> files;
  for (const ManifestRow& row : manifest.rows) files.push_back(row.file);
  const auto outcomes = run_batch(files, params);
  const CsvTable results = batch_results_table(manifest, outcomes);
  const CalibrationSet set = calibration_set_from_results(results, o.manifest);
  const Split split = split_samples(split_kind, set.fruit_ids);

  std::vector<ModelEvaluation> evaluations;
  for (WeightModelKind kind : kinds) evaluations.push_back(evaluate_model(kind, set, split));
  // The method's own volume error, on the test half: no weight model is fitted to it, so the
  // same figure serves every model.
  std::vector<double> volume_est, volume_true;
  for (const std::size_t i : split.test) {
    volume_est.push_back(set.features[i].volume_cm3);
    volume_true.push_back(set.true_volume_cm3[i]);
  }
  const ErrorStats volume_error = relative_error_stats(volume_est, volume_true);
  const auto stats_json = [](const ErrorStats& e) {
    return Json{{"mean", e.mean}, {"sd", e.sd}, {"samples", e.samples}};
  };

  if (!o.predictions_out.empty()) {
    CsvTable predictions;
    predictions.header = {"sample", "fruit_id", "mass_g"};
    for (WeightModelKind kind : kinds)
      predictions.header.push_back(std::string("pred_") + weight_model_name(kind) + "_g");
    for (std::size_t t = 0; t < split.test.size(); ++t) {
      const std::size_t i = split.test[t];
      std::vector<std::string> row = {std::to_string(i), set.fruit_ids[i],
                                      std::to_string(set.mass_g[i])};
      for (const ModelEvaluation& e : evaluations) row.push_back(std::to_string(e.predicted_g[t]));
      predictions.rows.push_back(std::move(row));
    }
    write_csv(o.predictions_out, predictions);
  }

  if (o.json) {
    Json models;
    for (std::size_t m = 0; m < kinds.size(); ++m) {
      Json pcw;
      for (std::size_t t = 0; t < kPcwTolerances.size(); ++t)
        pcw[tolerance_key(kPcwTolerances[t])] = evaluations[m].pcw[t];
      models[weight_model_name(kinds[m])] = {
          {"pcw", pcw},
          {"rmse_g", evaluations[m].rmse_g},
          {"mean_abs_rel_error", evaluations[m].mean_abs_rel_error},
          {"weight_error", stats_json(evaluations[m].weight_error)}};
    }
    print_json(
        {{"method", o.pipeline.method},
         {"split", o.split},
         {"samples",
          {{"fit", split.fit.size()}, {"test", split.test.size()}, {"failed", set.skipped_errors}}},
         {"volume_error", volume_error.samples > 0 ? stats_json(volume_error) : Json()},
         {"models", models}});
    return;
  }
  std::printf("%s, %s split: fit on %zu, test on %zu samples (%zu failed)\n",
              o.pipeline.method.c_str(), o.split.c_str(), split.fit.size(), split.test.size(),
              set.skipped_errors);
  std::printf("%-8s", "PCW@");
  for (double t : kPcwTolerances) std::printf("%8s", tolerance_key(t).c_str());
  std::printf("%10s %19s %19s\n", "rmse g", "weight err mean/sd", "volume err mean/sd");
  const auto percent_pair = [](const ErrorStats& e) {
    char buffer[48];
    if (e.samples == 0) return std::string("-");
    std::snprintf(buffer, sizeof buffer, "%+.2f%% / %.2f%%", 100 * e.mean, 100 * e.sd);
    return std::string(buffer);
  };
  for (std::size_t m = 0; m < kinds.size(); ++m) {
    std::printf("%-8s", weight_model_name(kinds[m]));
    for (double v : evaluations[m].pcw) std::printf("%8.3f", v);
    std::printf("%10.3f %19s %19s\n", evaluations[m].rmse_g,
                percent_pair(evaluations[m].weight_error).c_str(),
                percent_pair(volume_error).c_str());
  }
}

}  // namespace

void register_evaluate(CLI::App& root) {
  const auto [cmd, o] = add_command(
      root, "evaluate", "Fit weight models on one half of a manifest and report PCW on the other",
      run_evaluate);
  cmd->add_option("MANIFEST", o->manifest, "Manifest CSV (file,mass_g,fruit_id,...)")->required();
  add_pipeline_options(*cmd, o->pipeline);
  cmd->add_option("--model", o->model, "method1, method2, xxy, xyz, rf, or all (default)");
  cmd->add_option("--split", o->split, "fruit (default: no fruit in both halves) or alternate");
  cmd->add_option("--predictions-out", o->predictions_out, "CSV of per-sample test predictions");
  cmd->add_option("--jobs", o->jobs, "Worker threads (default 1)")->check(CLI::Range(1, 256));
  add_json_flag(*cmd, o->json);
}

}  // namespace fruitmesh::cli
