// The chamfer distance transform against brute-force Euclidean distances.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "fruitmesh/core/distance_transform.hpp"
#include "fruitmesh/core/error.hpp"

namespace fruitmesh {
namespace {

TEST(DistanceTransform, ChamferIsWithinItsBoundOfTheEuclideanDistance) {
  const int w = 40, h = 30;
  std::vector<std::uint8_t> marked(w * h, 0);
  const std::vector<std::pair<int, int>> seeds{{3, 4}, {30, 20}, {12, 25}};
  for (const auto& [u, v] : seeds) marked[v * w + u] = 1;
  const std::vector<double> d = chamfer_distance(marked, w, h);
  // Weights 1 and sqrt(2) overestimate a Euclidean distance by at most 1 / cos(22.5 deg) - 1
  // (the worst direction is half-way between the axis and the diagonal): 8.3%, and never
  // underestimate it.
  const double kChamferOver = 1.0 / std::cos(std::numbers::pi / 8) - 1.0 + 1e-12;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      double euclid = std::numeric_limits<double>::infinity();
      for (const auto& [a, b] : seeds) euclid = std::min(euclid, std::hypot(u - a, v - b));
      const double c = d[v * w + u];
      EXPECT_GE(c, euclid - 1e-12);
      EXPECT_LE(c, euclid * (1 + kChamferOver));
    }
  }
  EXPECT_EQ(d[4 * w + 3], 0.0);
  EXPECT_DOUBLE_EQ(d[4 * w + 5], 2.0);
}

TEST(DistanceTransform, EmptyMarksAreFarAndBadSizesRefused) {
  const std::vector<double> d = chamfer_distance(std::vector<std::uint8_t>(6, 0), 3, 2, 7.0);
  for (const double x : d) EXPECT_EQ(x, 7.0);
  EXPECT_THROW(chamfer_distance(std::vector<std::uint8_t>(5, 0), 3, 2), Error);
}

}  // namespace
}  // namespace fruitmesh
