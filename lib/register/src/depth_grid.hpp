#pragma once
// The nearest observed depth along each viewing direction (internal to the register module).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "fruitmesh/core/types.hpp"

namespace fruitmesh::detail {

// The nearest observed depth along each viewing direction: a grid over (x / z, y / z) holding
// the smallest camera z of the scene points in each cell. A posed template whose camera-facing
// surface lies clearly in front of what the camera saw through that cell cannot be there.
class DepthGrid {
 public:
  DepthGrid(const std::vector<Vec3>& points, double cell_rad) : cell_(cell_rad) {
    nearest_.reserve(points.size());
    for (const Vec3& p : points) {
      if (p.z() <= 0.0) continue;
      const auto [it, fresh] = nearest_.try_emplace(key(p), p.z());
      if (!fresh) it->second = std::min(it->second, p.z());
    }
  }
  // The same grid widened: each cell holds the smallest z of its 3 x 3 neighbourhood, so a
  // surface point within a cell of the observed silhouette (the pixels' own discretisation, a
  // sample's spacing) is never judged seen through.
  DepthGrid widened() const {
    DepthGrid wide(cell_);
    wide.nearest_.reserve(9 * nearest_.size());
    for (const auto& [k, z] : nearest_) {
      const std::int64_t u = k >> 32, v = k & 0xffffffff;
      for (std::int64_t du = -1; du <= 1; ++du) {
        for (std::int64_t dv = -1; dv <= 1; ++dv) {
          const auto [it, fresh] = wide.nearest_.try_emplace(((u + du) << 32) | (v + dv), z);
          if (!fresh) it->second = std::min(it->second, z);
        }
      }
    }
    return wide;
  }
  // Whether the point lies on the near side of a depth edge of the view: a neighbouring cell
  // saw only depth more than `jump` beyond the point's (an unwidened grid). Depth cameras are
  // least trustworthy there: stereo fattens the foreground across the edge, time of flight and
  // structured light mix the two depths into flying pixels.
  bool at_edge(const Vec3& p, double jump) const {
    const std::int64_t k = key(p), u = k >> 32, v = k & 0xffffffff;
    for (std::int64_t du = -1; du <= 1; ++du) {
      for (std::int64_t dv = -1; dv <= 1; ++dv) {
        if (du == 0 && dv == 0) continue;
        const auto it = nearest_.find(((u + du) << 32) | (v + dv));
        if (it != nearest_.end() && it->second > p.z() + jump) return true;
      }
    }
    return false;
  }
  // The smallest observed z in the point's cell, or 0 when the cell saw nothing.
  double observed_z(const Vec3& p) const {
    if (p.z() <= 0.0) return 0.0;
    const auto it = nearest_.find(key(p));
    return it == nearest_.end() ? 0.0 : it->second;
  }

 private:
  explicit DepthGrid(double cell_rad) : cell_(cell_rad) {}
  std::int64_t key(const Vec3& p) const {
    constexpr std::int64_t kOffset = 1 << 30;
    const auto cell = [&](double t) {
      return static_cast<std::int64_t>(std::floor(t / cell_)) + kOffset;
    };
    return (cell(p.x() / p.z()) << 32) | cell(p.y() / p.z());
  }
  double cell_;
  std::unordered_map<std::int64_t, double> nearest_;
};

}  // namespace fruitmesh::detail
