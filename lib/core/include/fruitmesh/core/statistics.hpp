#pragma once
/// \file
/// Order statistics and the compensated sum shared by the modules.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace fruitmesh {

/// Neumaier's compensated sum: within about one rounding of the exact sum of the terms
/// however many there are (exact for integer-valued terms that fit a double).
class CompensatedSum {
 public:
  void add(double term) {
    const double next = sum_ + term;
    compensation_ += std::abs(sum_) >= std::abs(term) ? (sum_ - next) + term : (term - next) + sum_;
    sum_ = next;
  }
  double value() const { return sum_ + compensation_; }

 private:
  double sum_ = 0, compensation_ = 0;
};

/// Median (mean of the two middle values for an even count, 0 for none); reorders `values`.
inline double median(std::vector<double>& values) {
  if (values.empty()) return 0.0;
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  const double lower =
      *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

/// The q-quantile of non-empty `values`, q in [0, 1]: the element of rank round(q (n - 1));
/// reorders `values`.
inline double quantile(std::vector<double>& values, double q) {
  const auto at = values.begin() + static_cast<std::ptrdiff_t>(
                                       std::lround(q * static_cast<double>(values.size() - 1)));
  std::nth_element(values.begin(), at, values.end());
  return *at;
}

}  // namespace fruitmesh
