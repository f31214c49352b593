#pragma once
/// \file
/// Many samples at once: a manifest's views estimated in parallel (one failed sample is a row
/// with its error, never a stopped run), and the results table `batch` writes and `calibrate`
/// reads back.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "fruitmesh/core/dataset.hpp"
#include "fruitmesh/pipeline/estimate.hpp"

namespace fruitmesh {

/// Loads one view: a cloud file, or a 16-bit depth PNG whose intrinsics (any format of
/// fruitmesh/core/intrinsics.hpp) sit beside it with the same stem: view.json, else view.yaml
/// or view.yml.
PointCloud load_view(const std::filesystem::path& file);
/// The depth image of a PNG view, with the intrinsics beside it as load_view finds them.
DepthImage load_depth_view(const std::filesystem::path& file);

struct SampleOutcome {
  bool ok = false;
  std::string error;                    ///< one line, when !ok
  EstimateResult result;                ///< when ok (one fruit a view)
  std::vector<ObjectEstimate> objects;  ///< when ok with BatchParams::all_objects: every object
  double ms = 0;                        ///< wall time of load and estimate
};

struct BatchParams {
  EstimateParams estimate;
  int jobs = 1;              ///< worker threads (TBB arena size); 1 runs in the calling thread
  bool all_objects = false;  ///< every object of each view (estimate_objects), not one fruit
};

/// Estimates every file. `progress(done, total)` is called after each sample, one call at a
/// time, from whichever thread finished it.
std::vector<SampleOutcome> run_batch(
    const std::vector<std::filesystem::path>& files, const BatchParams& params,
    const std::function<void(std::size_t, std::size_t)>& progress = {});

/// The results table: the manifest's columns, then docs/cli.md's
/// volume_cm3_est,depth_m,aabb_x_m,aabb_y_m,aabb_z_m,z_plane_m,watertight,status,error,ms,
/// then fruit_height_m and shape (the rf descriptors joined by ';'), which `calibrate` needs
/// (fruitmesh/weight/calibration.hpp reads it back).
/// With `per_object` (outcomes of BatchParams::all_objects), a column `object_id` follows the
/// manifest's and each object of a view is a row of its own (0 the largest; an object the chain
/// could not close is an error row with its id); a view that failed whole is one error row with
/// an empty object_id.
/// `row_samples`, when given, receives each table row's manifest row (outcome index).
CsvTable batch_results_table(const Manifest& manifest, const std::vector<SampleOutcome>& outcomes,
                             bool per_object = false,
                             std::vector<std::size_t>* row_samples = nullptr);

/// Shard I of N of a data set: the manifest's rows I, I + N, I + 2N, ... (`batch --shard I/N`,
/// one job of a cluster's array each).
struct Shard {
  std::size_t index = 0;
  std::size_t count = 1;
};
/// "I/N" with 0 <= I < N; Error otherwise.
Shard parse_shard(const std::string& text);
/// The manifest rows of `shard` among `rows`.
std::vector<std::size_t> shard_rows(std::size_t rows, const Shard& shard);

/// The columns a shard's results table carries after the unsharded table's, so that shards can
/// be joined and checked: `shard` ("I/N"), `sample` (the manifest row, from 0) and `samples`
/// (the manifest's row count).
inline constexpr const char* kShardColumns[] = {"shard", "sample", "samples"};
void add_shard_columns(CsvTable& table, const Shard& shard,
                       const std::vector<std::size_t>& row_samples, std::size_t samples);

/// Joins shard tables (`names` for the errors) into the table the unsharded batch writes:
/// rows in manifest order, the shard columns dropped. Error, naming the file, for tables with
/// another header or without the shard columns, shards of different N or data sets, a shard
/// given twice or missing (an overlap or a gap), a row outside its shard, or a sample of a
/// shard with no row (every sample has one: a view with nothing to measure is an error row).
CsvTable merge_shards(const std::vector<CsvTable>& tables, const std::vector<std::string>& names);

}  // namespace fruitmesh
