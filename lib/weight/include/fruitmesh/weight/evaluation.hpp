#pragma once
/// \file
/// The evaluation protocol of paper 000 (Sec. V, after ref. [23]): PCW, the percentage of
/// samples whose relative weight error lies within a tolerance, on a held-out half.

#include <cstddef>
#include <string>
#include <vector>

#include "fruitmesh/weight/calibration.hpp"
#include "fruitmesh/weight/models.hpp"

namespace fruitmesh {

/// The tolerances paper 000 reports (Fig. 8).
inline const std::vector<double> kPcwTolerances = {0.05, 0.10, 0.15, 0.20, 0.25, 0.30};

/// Fraction (0 to 1) of samples with |predicted - true| / true <= tolerance. Error when the
/// two lists differ in length or are empty.
double pcw(const std::vector<double>& predicted_g, const std::vector<double>& true_g,
           double tolerance);

enum class SplitKind {
  kAlternate,  ///< the paper's 1:1 split: samples 0, 2, 4, ... fit, 1, 3, 5, ... test
  kFruit,      ///< no fruit in both halves: fruits (by fruit_id, in order of first
               ///< appearance) alternate between the halves, every view of a fruit together
};

SplitKind split_kind_from_name(const std::string& name);  ///< "alternate" or "fruit"

struct Split {
  std::vector<std::size_t> fit;   ///< sample indices to calibrate on
  std::vector<std::size_t> test;  ///< sample indices to test on
};

/// Splits samples 0..n-1; `fruit_ids` has one entry per sample (needed for kFruit, where an
/// empty id is an error). Error when either half would be empty.
Split split_samples(SplitKind kind, const std::vector<std::string>& fruit_ids);

/// Mean and (population) standard deviation of relative errors, and how many there were.
struct ErrorStats {
  double mean = 0;
  double sd = 0;
  std::size_t samples = 0;
};

/// estimate / truth - 1 over the pairs whose truth is a positive finite number (others, NaN
/// for none, are skipped): mean and sd; samples = 0 (mean and sd 0) when none is left. Error when
/// the lists differ in length.
ErrorStats relative_error_stats(const std::vector<double>& estimate,
                                const std::vector<double>& truth);

/// One model fitted on a split's fit half and tested on its test half.
struct ModelEvaluation {
  WeightModel model;                ///< as fitted on the fit half
  std::vector<std::size_t> test;    ///< indices into the calibration set
  std::vector<double> predicted_g;  ///< one per test sample
  std::vector<double> pcw;          ///< one per kPcwTolerances entry, 0 to 1
  double rmse_g = 0;                ///< on the test half
  double mean_abs_rel_error = 0;    ///< on the test half
  ErrorStats weight_error;          ///< relative, predicted / true - 1, on the test half
};

ModelEvaluation evaluate_model(WeightModelKind kind, const CalibrationSet& samples,
                               const Split& split, const RandomForestParams& rf = {});

}  // namespace fruitmesh
