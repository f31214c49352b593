#pragma once
/// \file
/// A results table of `batch` (fruitmesh/pipeline/batch.hpp) read back as what the weight models
/// are fitted on: each sample's features and true mass.

#include <cstddef>
#include <string>
#include <vector>

#include "fruitmesh/core/dataset.hpp"
#include "fruitmesh/pipeline/features.hpp"

namespace fruitmesh {

/// The rows of a results table with status ok: their features and true masses. Error naming
/// the row when a needed column is missing or not a number.
struct CalibrationSet {
  std::vector<FruitFeatures> features;
  std::vector<double> mass_g;
  std::vector<std::string> fruit_ids;  ///< empty strings when the table has no fruit_id
  /// The manifest's true volume of each sample (cm^3), NaN where the table has none.
  std::vector<double> true_volume_cm3;
  std::size_t skipped_errors = 0;  ///< rows with status error, left out
};
CalibrationSet calibration_set_from_results(const CsvTable& results, const std::string& name);

}  // namespace fruitmesh
