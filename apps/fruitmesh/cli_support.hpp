#pragma once
// What every subcommand shares: JSON or text output, wall-clock stage timings.

#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>

#include "fruitmesh/core/stopwatch.hpp"
#include "fruitmesh/pipeline/estimate.hpp"

namespace CLI {
class App;
}

namespace fruitmesh::cli {

using Json = nlohmann::ordered_json;

/// Prints one JSON object on stdout.
void print_json(const Json& json);

/// A vector as a JSON array of three numbers, each times `scale` (1e3 for millimetres).
inline Json vec_json(const Vec3& v, double scale = 1.0) {
  return Json::array({v.x() * scale, v.y() * scale, v.z() * scale});
}

/// The pipeline settings estimate, batch and evaluate share; the defaults are the library's.
struct PipelineOptions {
  std::string method = strategy_name(EstimateParams{}.strategy);
  double sor_alpha = EstimateParams{}.segment.outliers.alpha;
  double veil_deg = EstimateParams{}.segment.veil.max_incidence_deg;
  std::size_t smoothing_k = EstimateParams{}.smoothing_k;
  std::string support = "auto";
};

/// Declares --method, --sor-alpha, --veil-deg, --smoothing-k and --support on a subcommand.
void add_pipeline_options(CLI::App& command, PipelineOptions& options);

/// The library parameters the options ask for; Error for an unknown method.
EstimateParams estimate_params(const PipelineOptions& options);

/// A 4x4 rigid transform from a JSON file: a bare nested array, or {"T_base_camera": [...]}.
/// Error naming the file when it is not one (rotation orthonormal to 1e-5, last row 0 0 0 1).
Mat4 read_transform(const std::string& file);

/// "yes" / "no" for human-readable reports.
inline const char* yes_no(bool value) { return value ? "yes" : "no"; }

}  // namespace fruitmesh::cli
