#pragma once
// What every subcommand shares: its declaration and common options, JSON or text output,
// wall-clock stage timings.

#include <CLI/CLI.hpp>
#include <iosfwd>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "fruitmesh/core/stopwatch.hpp"
#include "fruitmesh/pipeline/estimate.hpp"
#include "fruitmesh/register/template.hpp"

namespace fruitmesh::cli {

using Json = nlohmann::ordered_json;

/// Adds the subcommand `name` to `root`. Its options fill an Options that the subcommand owns,
/// and `run` gets them once the command line is parsed. Returns the subcommand and the
/// options, to declare the options on.
template <typename Options>
std::pair<CLI::App*, Options*> add_command(CLI::App& root, const std::string& name,
                                           const std::string& description,
                                           void (*run)(const Options&)) {
  const auto options = std::make_shared<Options>();
  CLI::App* command = root.add_subcommand(name, description);
  command->callback([options, run] { run(*options); });
  return {command, options.get()};
}

/// Declares --json: one JSON object on stdout instead of text.
void add_json_flag(CLI::App& command, bool& json);

/// An option's `each` callback that records that the option was given.
inline auto mark_given(bool& given) {
  return [&given](const std::string&) { given = true; };
}

/// Prints one JSON object on stdout.
void print_json(const Json& json);

/// Millimetres per metre: what the commands that report millimetres scale metres by.
constexpr double kMmPerM = 1e3;

/// A vector as a JSON array of three numbers, each times `scale` (kMmPerM for millimetres).
inline Json vec_json(const Vec3& v, double scale = 1.0) {
  return Json::array({v.x() * scale, v.y() * scale, v.z() * scale});
}

/// A command's `timings_ms`: its own stages `before` the library's, the library's `stages`, and
/// its own `after` them (the total last), each in the order given.
Json timings_json(const Timings& before, const Timings& stages, const Timings& after);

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

/// Declares --support (auto, table or none: what the fruit rests on).
void add_support_option(CLI::App& command, std::string& support);

/// The library parameters the options ask for; Error for an unknown method.
EstimateParams estimate_params(const PipelineOptions& options);

/// A 4x4 rigid transform from a JSON file: a bare nested array, or {"T_base_camera": [...]}.
/// Error naming the file when it is not one (rotation orthonormal to 1e-5, last row 0 0 0 1).
Mat4 read_transform(const std::string& file);

/// "yes" / "no" for human-readable reports.
inline const char* yes_no(bool value) { return value ? "yes" : "no"; }

/// The option --template-cache FILE of the commands that take --template (once per template,
/// in the same order).
void add_template_cache_option(CLI::App& command, std::vector<std::string>& caches);

/// The prepared template of each mesh file, through its cache file when `caches` names one
/// (read from it, or prepared and written to it: cached_template). Error, naming the file, for
/// a mesh the preparation refuses, a stale cache, or a cache count other than the templates'.
std::vector<std::unique_ptr<PoseTemplate>> prepare_templates(const std::vector<std::string>& meshes,
                                                             const std::vector<std::string>& caches,
                                                             const TemplateParams& params);

}  // namespace fruitmesh::cli
