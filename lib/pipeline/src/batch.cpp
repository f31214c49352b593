#include "fruitmesh/pipeline/batch.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>

#include "fruitmesh/core/cloud_io.hpp"
#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/core/stopwatch.hpp"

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
  const Stopwatch clock;
  SampleOutcome outcome;
  try {
    if (params.all_objects && lowercase_extension(file) == "png") {
      // A frame: its table is thinned in the image, not back-projected.
      outcome.objects =
          estimate_frame_objects(load_depth_view(file), params.estimate).scene.objects;
    } else if (params.all_objects) {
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
  outcome.ms = clock.elapsed_ms();
  return outcome;
}

}  // namespace

DepthImage load_depth_view(const std::filesystem::path& file) {
  // The sidecar in any format parse_intrinsics reads: view.json, else view.yaml or .yml.
  std::filesystem::path sidecar = file;
  for (const char* extension : {".json", ".yaml", ".yml"}) {
    sidecar.replace_extension(extension);
    if (std::filesystem::exists(sidecar)) break;
  }
  if (!std::filesystem::exists(sidecar)) sidecar.replace_extension(".json");  // names it
  return read_depth_image(file, sidecar);
}

PointCloud load_view(const std::filesystem::path& file) {
  if (lowercase_extension(file) == "png") return depth_to_cloud(load_depth_view(file));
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

/// The result columns of one estimate (docs/cli.md's order, then fruit_height_m and shape).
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
                             bool per_object, std::vector<std::size_t>* row_samples) {
  if (row_samples) row_samples->clear();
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
      if (row_samples) row_samples->push_back(i);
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
      if (row_samples) row_samples->push_back(i);
    }
  }
  return table;
}

Shard parse_shard(const std::string& text) {
  unsigned long long index = 0, count = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%llu/%llu%c", &index, &count, &tail) != 2 || count == 0 ||
      index >= count || text.find('-') != std::string::npos) {
    throw Error("--shard '" + text + "' is not I/N with 0 <= I < N");
  }
  return {static_cast<std::size_t>(index), static_cast<std::size_t>(count)};
}

std::vector<std::size_t> shard_rows(std::size_t rows, const Shard& shard) {
  std::vector<std::size_t> out;
  for (std::size_t i = shard.index; i < rows; i += shard.count) out.push_back(i);
  return out;
}

void add_shard_columns(CsvTable& table, const Shard& shard,
                       const std::vector<std::size_t>& row_samples, std::size_t samples) {
  if (row_samples.size() != table.rows.size()) throw Error("one sample per results row expected");
  for (const char* column : kShardColumns) table.header.emplace_back(column);
  const std::string name = std::to_string(shard.index) + "/" + std::to_string(shard.count);
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    table.rows[r].push_back(name);
    table.rows[r].push_back(std::to_string(row_samples[r]));
    table.rows[r].push_back(std::to_string(samples));
  }
}

/// Bounds on what a shard's columns may claim, so that a damaged file cannot ask for memory:
/// a hundred million views is far beyond any data set a batch runs.
constexpr std::size_t kMaxSamples = 100'000'000;

CsvTable merge_shards(const std::vector<CsvTable>& tables, const std::vector<std::string>& names) {
  if (tables.empty() || tables.size() != names.size()) throw Error("merge needs shard tables");
  const std::size_t width = tables.front().header.size();
  if (width < 3 || !std::equal(std::begin(kShardColumns), std::end(kShardColumns),
                               tables.front().header.end() - 3)) {
    throw Error(names.front() +
                ": not a shard of batch --shard (no shard, sample, samples columns)");
  }
  struct Row {
    std::size_t sample;
    std::size_t file;
    std::size_t order;
  };
  std::vector<Row> rows;
  std::size_t count = 0, samples = 0;
  std::vector<bool> seen;
  bool first = true;
  for (std::size_t f = 0; f < tables.size(); ++f) {
    const CsvTable& t = tables[f];
    if (t.header != tables.front().header) {
      throw Error(names[f] + ": its columns differ from " + names.front() + "'s");
    }
    // A shard past the manifest's end is a header alone: nothing to join, and nothing lost
    // (a shard that lost every row is found missing below).
    if (t.rows.empty()) continue;
    const std::string& where = names[f];
    const std::string& name = t.rows.front()[width - 3];
    const Shard shard = parse_shard(name);
    const std::size_t total =
        parse_count_field(t.rows.front()[width - 1], where + " samples", kMaxSamples);
    if (first) {
      if (shard.count > kMaxSamples) throw Error(where + ": shard " + name + ": too many shards");
      count = shard.count;
      samples = total;
      seen.assign(count, false);
      first = false;
    }
    if (shard.count != count || total != samples) {
      throw Error(where + ": shard " + name + " of " + std::to_string(total) +
                  " samples does not belong with the other shards");
    }
    if (seen[shard.index]) throw Error(where + ": shard " + name + " is given twice (overlap)");
    seen[shard.index] = true;
    std::vector<bool> has(samples, false);
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      const auto& row = t.rows[r];
      const std::string at = where + " row " + std::to_string(r + 2);
      if (row[width - 3] != name || row[width - 1] != t.rows.front()[width - 1]) {
        throw Error(at + ": rows of two shards in one file");
      }
      const std::size_t sample = parse_count_field(row[width - 2], at + " sample", kMaxSamples);
      if (sample >= samples || sample % count != shard.index) {
        throw Error(at + ": sample " + row[width - 2] + " is not in shard " + name);
      }
      rows.push_back({sample, f, r});
      has[sample] = true;
    }
    // Every sample has at least one row (a view with nothing to measure is an error row), so
    // a sample of the shard without one was lost: a truncated or filtered file.
    for (std::size_t i : shard_rows(samples, shard)) {
      if (!has[i]) throw Error(where + ": sample " + std::to_string(i) + " is missing (a gap)");
    }
  }
  if (first) throw Error(names.front() + ": no shard holds a row");
  for (std::size_t i = 0; i < count; ++i) {
    if (!seen[i] && !shard_rows(samples, {i, count}).empty()) {
      throw Error("shard " + std::to_string(i) + "/" + std::to_string(count) +
                  " is missing (a gap)");
    }
  }
  std::stable_sort(rows.begin(), rows.end(),
                   [](const Row& a, const Row& b) { return a.sample < b.sample; });
  CsvTable merged;
  merged.header.assign(tables.front().header.begin(), tables.front().header.end() - 3);
  for (const Row& r : rows) {
    const auto& row = tables[r.file].rows[r.order];
    merged.rows.emplace_back(row.begin(), row.end() - 3);
  }
  return merged;
}

}  // namespace fruitmesh
