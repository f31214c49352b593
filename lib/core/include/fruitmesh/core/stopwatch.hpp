#pragma once
/// \file
/// Wall time of a stage, for the `timings_ms` every result reports: one clock for the library
/// and the command line.

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace fruitmesh {

/// Milliseconds since construction or the last restart(), on the steady clock.
class Stopwatch {
 public:
  double elapsed_ms() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_)
        .count();
  }
  void restart() { start_ = std::chrono::steady_clock::now(); }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

/// Stage names and their milliseconds, in the order the stages ran.
using Timings = std::vector<std::pair<std::string, double>>;

/// Runs stage(), appends (name, its milliseconds) to `timings` and returns what it returned.
template <typename Stage>
auto timed(Timings& timings, const char* name, Stage&& stage) {
  const Stopwatch clock;
  auto result = stage();
  timings.emplace_back(name, clock.elapsed_ms());
  return result;
}

}  // namespace fruitmesh
