// fruitmesh compare INPUT|MANIFEST.csv [--methods a,b,...] [--truth-mesh MESH] [--meshes DIR]:
// the volume strategies side by side on one view, or their bias and spread over a dataset.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "fruitmesh/core/dataset.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/core/statistics.hpp"
#include "fruitmesh/pipeline/batch.hpp"
#include "fruitmesh/pipeline/estimate.hpp"

namespace fruitmesh::cli {
namespace {

struct CompareOptions {
  std::string support = "auto";
  std::string input;
  std::vector<std::string> methods;
  std::string truth_mesh;
  std::string meshes;  // --meshes DIR: each strategy's mesh written there
  int jobs = 1;
  bool json = false;
};

// The named methods, or every method (Poisson's mesher is capped, so a data set is safe:
// docs/strategies.md).
std::vector<NamedStrategy> chosen_methods(const CompareOptions& o) {
  const std::span<const NamedStrategy> offered = offered_strategies();
  if (o.methods.empty()) return {offered.begin(), offered.end()};
  std::vector<NamedStrategy> methods;
  for (const std::string& name : o.methods) {
    strategy_from_name(name);  // Error naming the offered ones for any other name
    methods.push_back(*std::ranges::find_if(
        offered, [&](const NamedStrategy& entry) { return name == entry.name; }));
  }
  return methods;
}

/// The volume of a closed truth mesh, cm^3; Error when it is open (its volume means nothing).
double truth_mesh_volume_cm3(const std::string& path) {
  const Mesh mesh = read_mesh(path).mesh;
  const MeshTopology topology = analyze_topology(mesh);
  if (!topology.closed || !topology.oriented) {
    throw Error(path + ": the truth mesh is not closed and oriented, its volume is undefined");
  }
  return std::abs(signed_volume_m3(mesh)) * 1e6;
}

Json number_or_null(std::optional<double> value) { return value ? Json(*value) : Json(nullptr); }

/// The directory --meshes names, made when missing; Error when it is something else.
std::filesystem::path meshes_directory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir)) {
    throw Error("--meshes " + dir + ": not a directory" + (ec ? " (" + ec.message() + ")" : ""));
  }
  return dir;
}

/// Writes a strategy's closed mesh as <method>.ply in `dir` and returns that file name, which
/// the JSON's `mesh` holds (relative to its `meshes_dir`).
std::string write_strategy_mesh(const std::filesystem::path& dir, const NamedStrategy& method,
                                const Mesh& mesh) {
  const std::string file = std::string(method.name) + ".ply";
  write_mesh(dir / file, mesh);
  return file;
}

void compare_one(const CompareOptions& o, const std::optional<double>& truth_cm3) {
  const PointCloud cloud = load_view(o.input);
  const std::optional<std::filesystem::path> meshes =
      o.meshes.empty() ? std::nullopt : std::optional(meshes_directory(o.meshes));
  Json rows = Json::array();
  if (!o.json) {
    std::printf("%s: truth %s\n", o.input.c_str(),
                truth_cm3 ? (std::to_string(*truth_cm3) + " cm^3").c_str() : "unknown");
    std::printf("%-18s %11s %9s %10s %9s %9s  %s\n", "method", "volume_cm3", "rel_err",
                "watertight", "vertices", "ms", "error");
  }
  for (const NamedStrategy& method : chosen_methods(o)) {
    EstimateParams params;
    params.strategy = method.strategy;
    params.segment.support = support_from_name(o.support);
    Stopwatch clock;
    Json row;
    row["method"] = method.name;
    std::optional<EstimateResult> estimated;
    try {
      estimated = estimate_fruit(cloud, params);
    } catch (const Error& e) {
      row["status"] = "error";
      row["error"] = e.what();
      if (!o.json) {
        std::printf("%-18s %11s %9s %10s %9s %9.1f  %s\n", method.name, "-", "-", "no", "-",
                    clock.elapsed_ms(), e.what());
      }
    }
    if (estimated) {
      // A mesh that cannot be written is the command's error, not the strategy's.
      const EstimateResult& result = *estimated;
      const double ms = clock.elapsed_ms();
      const double volume = result.features.volume_cm3;
      const std::optional<double> rel =
          truth_cm3 ? std::optional<double>(volume / *truth_cm3 - 1.0) : std::nullopt;
      row["status"] = "ok";
      row["volume_cm3"] = volume;
      row["rel_error"] = number_or_null(rel);
      row["watertight"] = result.watertight;
      row["vertices"] = result.mesh_camera.num_vertices();
      row["ms"] = ms;
      if (meshes) row["mesh"] = write_strategy_mesh(*meshes, method, result.mesh_camera);
      if (!o.json) {
        // Rounded to two decimals, as the manifest table's bias is.
        char rel_text[32] = "-";
        if (rel) std::snprintf(rel_text, sizeof rel_text, "%.2f%%", *rel * 100);
        std::printf("%-18s %11.3f %9s %10s %9zu %9.1f\n", method.name, volume, rel_text,
                    yes_no(result.watertight), result.mesh_camera.num_vertices(), ms);
      }
    }
    rows.push_back(row);
  }
  if (meshes && !o.json) std::printf("meshes -> %s\n", o.meshes.c_str());
  if (o.json) {
    Json j;
    j["input"] = o.input;
    j["truth_volume_cm3"] = number_or_null(truth_cm3);
    if (meshes) j["meshes_dir"] = o.meshes;
    j["strategies"] = rows;
    print_json(j);
  }
}

double as_double(std::size_t n) { return static_cast<double>(n); }

/// Mean and sample standard deviation; NaN when there are too few values.
std::pair<double, double> mean_sd(const std::vector<double>& values) {
  if (values.empty()) return {NAN, NAN};
  double mean = 0;
  for (double v : values) mean += v;
  mean /= as_double(values.size());
  if (values.size() < 2) return {mean, NAN};
  double sum2 = 0;
  for (double v : values) sum2 += (v - mean) * (v - mean);
  return {mean, std::sqrt(sum2 / as_double(values.size() - 1))};
}

/// A failure's reason without the file name batch puts first, so equal reasons group.
std::string reason_of(const std::string& error, const std::string& file) {
  const std::string prefix = file + ": ";
  return error.rfind(prefix, 0) == 0 ? error.substr(prefix.size()) : error;
}

void compare_manifest(const CompareOptions& o, const std::optional<double>& truth_mesh_cm3) {
  const Manifest manifest = read_manifest(o.input);
  std::vector<std::filesystem::path> files;
  for (const ManifestRow& row : manifest.rows) files.push_back(row.file);
  // The meshes drawn are the first sample's, one view seen by every strategy.
  const std::optional<std::filesystem::path> meshes =
      o.meshes.empty() || files.empty() ? std::nullopt : std::optional(meshes_directory(o.meshes));
  Json rows = Json::array();
  if (!o.json) {
    std::printf("%s: %zu samples\n", o.input.c_str(), files.size());
    std::printf("%-18s %6s %11s %9s %9s %9s %10s  %s\n", "method", "ok", "watertight", "bias",
                "spread", "mean|e|", "median_ms", "failures");
  }
  for (const NamedStrategy& method : chosen_methods(o)) {
    BatchParams params;
    params.estimate.strategy = method.strategy;
    params.estimate.segment.support = support_from_name(o.support);
    params.jobs = o.jobs;
    const std::vector<SampleOutcome> outcomes = run_batch(files, params);
    std::vector<double> errors, ms;
    std::size_t ok = 0, watertight = 0, vertices = 0;
    std::map<std::string, std::size_t> failures;
    double abs_sum = 0;
    for (std::size_t i = 0; i < outcomes.size(); ++i) {
      const SampleOutcome& s = outcomes[i];
      ms.push_back(s.ms);
      if (!s.ok) {
        ++failures[reason_of(s.error, files[i].string())];
        continue;
      }
      ++ok;
      watertight += s.result.watertight ? 1 : 0;
      vertices += s.result.mesh_camera.num_vertices();
      const std::optional<double> truth =
          truth_mesh_cm3 ? truth_mesh_cm3 : manifest.rows[i].volume_cm3;
      if (truth) {
        errors.push_back(s.result.features.volume_cm3 / *truth - 1.0);
        abs_sum += std::abs(errors.back());
      }
    }
    const auto [bias, spread] = mean_sd(errors);
    const double mean_abs = errors.empty() ? NAN : abs_sum / as_double(errors.size());
    Json failure_list = Json::array();
    for (const auto& [reason, count] : failures) {
      failure_list.push_back({{"reason", reason}, {"count", count}});
    }
    Json row;
    row["method"] = method.name;
    row["samples"] = outcomes.size();
    row["ok"] = ok;
    row["watertight"] = watertight;
    row["watertight_rate"] =
        outcomes.empty() ? NAN : as_double(watertight) / as_double(outcomes.size());
    row["with_truth"] = errors.size();
    row["bias"] = bias;
    row["spread"] = spread;
    row["mean_abs_rel_error"] = mean_abs;
    row["median_ms"] = median(ms);
    row["mean_vertices"] = ok > 0 ? as_double(vertices) / as_double(ok) : NAN;
    row["failures"] = failure_list;
    if (meshes) {
      row["mesh"] = outcomes[0].ok
                        ? Json(write_strategy_mesh(*meshes, method, outcomes[0].result.mesh_camera))
                        : Json(nullptr);
    }
    rows.push_back(row);
    if (!o.json) {
      std::printf(
          "%-18s %6zu %10.1f%% %8.2f%% %8.2f%% %8.2f%% %10.1f  %zu\n", method.name, ok,
          outcomes.empty() ? 0.0 : 100.0 * as_double(watertight) / as_double(outcomes.size()),
          100 * bias, 100 * spread, 100 * mean_abs, median(ms), outcomes.size() - ok);
      for (const auto& [reason, count] : failures) {
        std::printf("    %zu x %s\n", count, reason.c_str());
      }
    }
  }
  if (meshes && !o.json) {
    std::printf("meshes of %s -> %s\n", files[0].string().c_str(), o.meshes.c_str());
  }
  if (o.json) {
    Json j;
    j["manifest"] = o.input;
    j["samples"] = files.size();
    j["truth"] = truth_mesh_cm3 ? "truth-mesh" : "manifest volume_cm3";
    if (meshes) {
      j["meshes_dir"] = o.meshes;
      j["mesh_sample"] = files[0].string();
    }
    j["strategies"] = rows;
    print_json(j);
  }
}

void run_compare(const CompareOptions& o) {
  chosen_methods(o);  // an unknown method fails before any work
  const std::optional<double> truth_mesh_cm3 =
      o.truth_mesh.empty() ? std::nullopt
                           : std::optional<double>(truth_mesh_volume_cm3(o.truth_mesh));
  if (lowercase_extension(o.input) == "csv") {
    compare_manifest(o, truth_mesh_cm3);
  } else {
    compare_one(o, truth_mesh_cm3);
  }
}

}  // namespace

void register_compare(CLI::App& root) {
  const auto [cmd, o] = add_command(
      root, "compare",
      "Volume strategies side by side on one view or a manifest (docs/strategies.md)", run_compare);
  cmd->add_option("INPUT", o->input,
                  "One view (cloud, or depth .png with its .json beside it), or a MANIFEST.csv")
      ->required();
  cmd->add_option("--methods", o->methods, "Comma-separated methods (default: all)")
      ->delimiter(',');
  cmd->add_option("--truth-mesh", o->truth_mesh, "Closed mesh whose volume is the truth");
  cmd->add_option("--meshes", o->meshes,
                  "Write each strategy's closed mesh (camera frame, metres) as DIR/<method>.ply; "
                  "on a manifest, the first sample's. `report` draws them")
      ->type_name("DIR");
  cmd->add_option("--jobs", o->jobs, "Worker threads on a manifest (default 1)")
      ->check(CLI::Range(1, 256));
  add_support_option(*cmd, o->support);
  add_json_flag(*cmd, o->json);
}

}  // namespace fruitmesh::cli
