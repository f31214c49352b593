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

/// The results table: the manifest's columns, then DESIGN.md's
/// volume_cm3_est,depth_m,aabb_x_m,aabb_y_m,aabb_z_m,z_plane_m,watertight,status,error,ms,
/// then fruit_height_m and shape (the rf descriptors joined by ';'), which `calibrate` needs
/// (fruitmesh/weight/calibration.hpp reads it back).
/// With `per_object` (outcomes of BatchParams::all_objects), a column `object_id` follows the
/// manifest's and each object of a view is a row of its own (0 the largest; an object the chain
/// could not close is an error row with its id); a view that failed whole is one error row with
/// an empty object_id.
CsvTable batch_results_table(const Manifest& manifest, const std::vector<SampleOutcome>& outcomes,
                             bool per_object = false);

}  // namespace fruitmesh
