#include "fruitmesh/pipeline/batch.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>

#include "fruitmesh/core/cloud_io.hpp"
#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"

namespace fruitmesh {
namespace {

/// %.9g, and an empty field for NaN (a figure that does not exist, as z_plane_m with no table).
std::string format_number(double value) {
  if (std::isnan(value)) return "";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", value);
  return buffer;
}

SampleOutcome run_sample(const std::filesystem::path& file, const BatchParams& params) {
  const auto start = std::chrono::steady_clock::now();
  SampleOutcome outcome;
  try {
    if (params.all_objects) {
      outcome.objects = estimate_objects(load_view(file), params.estimate).objects;
    } else {
      outcome.result = estimate_fruit(load_view(file), params.estimate);
    }
    outcome.ok = true;
  } catch (const Error& e) {
    outcome.error = e.what();
  } catch (const std::exception& e) {
    outcome.error = std::string("internal error: ") + e.what();
  }
  outcome.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return outcome;
}

}  // namespace

PointCloud load_view(const std::filesystem::path& file) {
  if (lowercase_extension(file) == "png") {
    // The sidecar in any format parse_intrinsics reads: view.json, else view.yaml or .yml.
    std::filesystem::path sidecar = file;
    for (const char* extension : {".json", ".yaml", ".yml"}) {
      sidecar.replace_extension(extension);
      if (std::filesystem::exists(sidecar)) break;
    }
    if (!std::filesystem::exists(sidecar)) sidecar.replace_extension(".json");  // names it
    return depth_to_cloud(read_depth_image(file, sidecar));
  }
  return read_cloud(file).cloud;
}

std::vector<SampleOutcome> run_batch(
    const std::vector<std::filesystem::path>& files, const BatchParams& params,
    const std::function<void(std::size_t, std::size_t)>& progress) {
  if (params.jobs < 1) throw Error("jobs must be at least 1");
  std::vector<SampleOutcome> outcomes(files.size());
  std::mutex progress_mutex;
  std::size_t done = 0;
  const auto one = [&](std::size_t i) {
    outcomes[i] = run_sample(files[i], params);
    if (progress) {
      const std::lock_guard<std::mutex> lock(progress_mutex);
      progress(++done, files.size());
    }
  };
  if (params.jobs == 1) {
    for (std::size_t i = 0; i < files.size(); ++i) one(i);
  } else {
    tbb::task_arena arena(params.jobs);
    arena.execute([&] { tbb::parallel_for(std::size_t{0}, files.size(), one); });
  }
  return outcomes;
}

namespace {

/// The result columns of one estimate (DESIGN.md's order, then fruit_height_m and shape).
void append_result(std::vector<std::string>& row, const EstimateResult& r, double ms) {
  const FruitFeatures& f = r.features;
  std::string shape;
  for (double v : f.shape) shape += (shape.empty() ? "" : ";") + format_number(v);
  for (double v : {f.volume_cm3, f.depth_m, f.aabb_x_m, f.aabb_y_m, f.aabb_z_m, r.z_plane_m}) {
    row.push_back(format_number(v));
  }
  row.insert(row.end(), {r.watertight ? "true" : "false", "ok", "", format_number(ms),
                         format_number(f.height_m), shape});
}

void append_error(std::vector<std::string>& row, const std::string& error, double ms) {
  row.insert(row.end(),
             {"", "", "", "", "", "", "false", "error", error, format_number(ms), "", ""});
}

}  // namespace

CsvTable batch_results_table(const Manifest& manifest, const std::vector<SampleOutcome>& outcomes,
                             bool per_object) {
  if (manifest.rows.size() != outcomes.size()) throw Error("results and manifest differ in length");
  CsvTable table;
  table.header = manifest.header;
  if (per_object) table.header.emplace_back("object_id");
  for (const char* column :
       {"volume_cm3_est", "depth_m", "aabb_x_m", "aabb_y_m", "aabb_z_m", "z_plane_m", "watertight",
        "status", "error", "ms", "fruit_height_m", "shape"}) {
    table.header.emplace_back(column);
  }
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const SampleOutcome& o = outcomes[i];
    if (!per_object || !o.ok) {
      std::vector<std::string> row = manifest.rows[i].fields;
      if (per_object) row.emplace_back();
      if (o.ok) {
        append_result(row, o.result, o.ms);
      } else {
        append_error(row, o.error, o.ms);
      }
      table.rows.push_back(std::move(row));
      continue;
    }
    for (std::size_t id = 0; id < o.objects.size(); ++id) {
      std::vector<std::string> row = manifest.rows[i].fields;
      row.push_back(std::to_string(id));
      if (o.objects[id].ok) {
        append_result(row, o.objects[id].result, o.ms);
      } else {
        append_error(row, o.objects[id].error, o.ms);
      }
      table.rows.push_back(std::move(row));
    }
  }
  return table;
}

}  // namespace fruitmesh
