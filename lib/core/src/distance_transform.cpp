#include "fruitmesh/core/distance_transform.hpp"

#include <algorithm>
#include <cstddef>
#include <numbers>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh {

std::vector<double> chamfer_distance(const std::vector<std::uint8_t>& marked, int width, int height,
                                     double far) {
  if (width < 0 || height < 0 ||
      marked.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    throw Error("distance transform: the marks do not fill a width x height grid");
  }
  std::vector<double> d(marked.size(), far);
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (marked[i] != 0) d[i] = 0.0;
  }
  const auto relax = [&](int u, int v, int du, int dv, double weight) {
    const int a = u + du, b = v + dv;
    if (a < 0 || b < 0 || a >= width || b >= height) return;
    double& here = d[static_cast<std::size_t>(v) * width + u];
    here = std::min(here, d[static_cast<std::size_t>(b) * width + a] + weight);
  };
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      relax(u, v, -1, 0, 1.0);
      relax(u, v, 0, -1, 1.0);
      relax(u, v, -1, -1, std::numbers::sqrt2);
      relax(u, v, 1, -1, std::numbers::sqrt2);
    }
  }
  for (int v = height - 1; v >= 0; --v) {
    for (int u = width - 1; u >= 0; --u) {
      relax(u, v, 1, 0, 1.0);
      relax(u, v, 0, 1, 1.0);
      relax(u, v, 1, 1, std::numbers::sqrt2);
      relax(u, v, -1, 1, std::numbers::sqrt2);
    }
  }
  return d;
}

}  // namespace fruitmesh
