// fruitmesh calibrate RESULTS.csv --model KIND --out MODEL.json: fit a weight model to the
// true masses of a batch's results.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "fruitmesh/core/dataset.hpp"
#include "fruitmesh/weight/calibration.hpp"
#include "fruitmesh/weight/models.hpp"

namespace fruitmesh::cli {
namespace {

struct CalibrateOptions {
  std::string results;
  std::string model;
  std::string out;
  std::string collection;
  bool json = false;
};

void run_calibrate(const CalibrateOptions& o) {
  const WeightModelKind kind = weight_model_kind_from_name(o.model);
  const CalibrationSet set = calibration_set_from_results(read_csv(o.results), o.results);
  WeightModel model = fit_weight_model(kind, set.features, set.mass_g);
  model.calibration_collection = o.collection;
  write_weight_model(o.out, model);
  if (o.json) {
    print_json({{"model", weight_model_name(kind)},
                {"samples", model.calibration_samples},
                {"skipped_errors", set.skipped_errors},
                {"coefficients", model.coefficients},
                {"features", model.feature_names},
                {"intercept_g", model.intercept_g},
                {"rmse_g", model.calibration_rmse_g},
                {"mean_abs_rel_error", model.calibration_mean_abs_rel_error},
                {"collection", model.calibration_collection},
                {"out", o.out}});
    return;
  }
  std::printf("%s on %zu samples (%zu error rows skipped): rmse %.3f g, mean |rel error| %.2f%%\n",
              weight_model_name(kind), model.calibration_samples, set.skipped_errors,
              model.calibration_rmse_g, 100 * model.calibration_mean_abs_rel_error);
  for (std::size_t i = 0; i < model.coefficients.size(); ++i) {
    std::printf("  %.6g g per %s\n", model.coefficients[i], model.feature_names[i].c_str());
  }
  if (model.intercept_g != 0) std::printf("  intercept %.6g g\n", model.intercept_g);
  std::printf("  -> %s\n", o.out.c_str());
}

}  // namespace

void register_calibrate(CLI::App& root) {
  const auto [cmd, o] =
      add_command(root, "calibrate", "Fit a weight model to batch results", run_calibrate);
  cmd->add_option("RESULTS", o->results, "Results CSV from 'fruitmesh batch'")->required();
  cmd->add_option("--model", o->model, "method1, method2, xxy, xyz or rf")->required();
  cmd->add_option("--out", o->out, "Model JSON to write")->required();
  cmd->add_option("--collection", o->collection,
                  "Name of the data the model is fitted on, stored in the model file");
  add_json_flag(*cmd, o->json);
}

}  // namespace fruitmesh::cli
