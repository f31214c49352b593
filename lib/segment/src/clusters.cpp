#include "fruitmesh/segment/clusters.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>

#include "fruitmesh/core/cell_key.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/kdtree.hpp"

namespace fruitmesh {
namespace {

// Cells of the grid path are cubes of side tolerance / sqrt(3) shrunk by this factor: their
// diagonal stays below the tolerance by far more than the rounding of binning a point
// ((x - min) / side: ~1e-16 relative per step, at most 2^20 cells), so any two points of one
// cell are linked without a test, and every pair the test would link lies in cells at most
// two apart along each axis.
constexpr double kCliqueSideFactor = 1.0 - 1e-6;

// The grid is used up to this many cells along an axis (keys take 21 bits per axis); a
// tolerance far below the cloud's extent goes to the kd-tree instead.
constexpr double kMaxCellsPerAxis = 1 << 20;

// Linked: the test and the arithmetic of KdTree::radius (squared differences summed x, y, z,
// compared with tolerance^2), so that both paths build the same graph.
bool linked(const Vec3& q, const Vec3& p, double tolerance_sq) {
  const double dx = q.x() - p.x(), dy = q.y() - p.y(), dz = q.z() - p.z();
  return dx * dx + dy * dy + dz * dz <= tolerance_sq;
}

// Region growing over a kd-tree: the general path.
template <typename OnComponent>
void grow_with_kdtree(const PointCloud& cloud, double tolerance_m, OnComponent&& on_component) {
  const KdTree tree(cloud.points);
  const std::size_t n = cloud.size();
  std::vector<bool> visited(n, false);
  std::vector<std::size_t> component, neighbours;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (visited[seed]) continue;
    // The component list doubles as the breadth-first queue.
    component.assign(1, seed);
    visited[seed] = true;
    for (std::size_t head = 0; head < component.size(); ++head) {
      tree.radius_indices(cloud.points[component[head]], tolerance_m, neighbours);
      for (std::size_t j : neighbours) {
        if (!visited[j]) {
          visited[j] = true;
          component.push_back(j);
        }
      }
    }
    on_component(component);
  }
}

// Components over a grid of cells each of which is a clique (any two of its points linked):
// cells are joined by union-find wherever some pair of their points is linked, first between
// face-, edge- and corner-adjacent cells, then between cells two apart, most of which the
// first pass has joined already. Points far apart are never compared, and points of one cell
// never; the components are those of the point graph, so the same as the kd-tree path's.
class CliqueGrid {
 public:
  // False when the grid would be too fine (then the kd-tree path runs).
  bool build(const std::vector<Vec3>& points, double tolerance_m) {
    const std::size_t n = points.size();
    Vec3 lo = points.front(), hi = points.front();
    for (const Vec3& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const double side = tolerance_m / std::sqrt(3.0) * kCliqueSideFactor;
    if (!((hi - lo).maxCoeff() / side <= kMaxCellsPerAxis)) return false;

    std::vector<std::pair<std::uint64_t, std::size_t>> keyed(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto cell = [&](int axis) {
        return static_cast<std::uint64_t>((points[i][axis] - lo[axis]) / side);
      };
      keyed[i] = {pack_cell_key(cell(0), cell(1), cell(2)), i};
    }
    std::sort(keyed.begin(), keyed.end());
    slot_point_.resize(n);
    slot_index_.resize(n);
    for (std::size_t s = 0; s < n; ++s) {
      const auto [key, i] = keyed[s];
      if (cell_key_.empty() || cell_key_.back() != key) {
        cell_key_.push_back(key);
        cell_begin_.push_back(s);
      }
      slot_point_[s] = points[i];
      slot_index_[s] = i;
    }
    cell_begin_.push_back(n);
    parent_.resize(cell_key_.size());
    for (std::size_t c = 0; c < parent_.size(); ++c) parent_[c] = c;
    return true;
  }

  // Joins every pair of cells holding a linked pair of points.
  void join_linked_cells(double tolerance_sq) {
    for (const int reach : {1, 2}) {
      for (std::size_t c = 0; c < cell_key_.size(); ++c) {
        for_each_later_cell_within(c, reach, [&](std::size_t other) {
          const std::size_t a = find(c), b = find(other);
          if (a != b && cells_linked(c, other, tolerance_sq))
            parent_[std::max(a, b)] = std::min(a, b);
        });
      }
    }
  }

  // Each point's component, as the root cell of its own.
  std::vector<std::size_t> point_roots() {
    std::vector<std::size_t> root(slot_index_.size());
    for (std::size_t c = 0; c < cell_key_.size(); ++c) {
      const std::size_t r = find(c);
      for (std::size_t s = cell_begin_[c]; s < cell_begin_[c + 1]; ++s) root[slot_index_[s]] = r;
    }
    return root;
  }

 private:
  std::size_t find(std::size_t c) {
    while (parent_[c] != c) {
      parent_[c] = parent_[parent_[c]];  // path halving
      c = parent_[c];
    }
    return c;
  }

  bool cells_linked(std::size_t a, std::size_t b, double tolerance_sq) const {
    for (std::size_t s = cell_begin_[a]; s < cell_begin_[a + 1]; ++s) {
      for (std::size_t t = cell_begin_[b]; t < cell_begin_[b + 1]; ++t) {
        if (linked(slot_point_[s], slot_point_[t], tolerance_sq)) return true;
      }
    }
    return false;
  }

  // Calls visit(other) for the occupied cells after c (in key order) whose offsets from c are
  // all within `reach` along every axis, and, for reach 2, not all within 1 (those were the
  // first pass's).
  template <typename Visit>
  void for_each_later_cell_within(std::size_t c, int reach, Visit&& visit) const {
    const std::uint64_t key = cell_key_[c];
    const auto [cx, cy, cz] = unpack_cell_key(key);
    for (std::int64_t x = cx; x <= cx + reach; ++x) {  // earlier x: earlier keys
      for (std::int64_t y = std::max<std::int64_t>(cy - reach, 0); y <= cy + reach; ++y) {
        const bool column_near = x - cx <= 1 && std::abs(y - cy) <= 1;
        // The cells (x, y, cz - reach .. cz + reach) are consecutive keys.
        const auto column = [&](std::int64_t z) {
          return pack_cell_key(static_cast<std::uint64_t>(x), static_cast<std::uint64_t>(y),
                               static_cast<std::uint64_t>(z));
        };
        const std::uint64_t first =
            std::max(column(std::max<std::int64_t>(cz - reach, 0)), key + 1);
        const std::uint64_t last = column(cz + reach);
        for (auto it = std::lower_bound(cell_key_.begin(), cell_key_.end(), first);
             it != cell_key_.end() && *it <= last; ++it) {
          const std::int64_t z = unpack_cell_key(*it)[2];
          if (reach == 2 && column_near && std::abs(z - cz) <= 1) continue;
          visit(static_cast<std::size_t>(it - cell_key_.begin()));
        }
      }
    }
  }

  std::vector<Vec3> slot_point_;         // points in cell order
  std::vector<std::size_t> slot_index_;  // their indices in the cloud
  std::vector<std::uint64_t> cell_key_;  // increasing
  std::vector<std::size_t> cell_begin_;  // first slot of each cell, then n
  std::vector<std::size_t> parent_;      // union-find over cells
};

// The components in order of their lowest index, each listed in increasing order, as the
// kd-tree path's seeds in index order find them.
template <typename OnComponent>
bool grow_with_grid(const PointCloud& cloud, double tolerance_m, OnComponent&& on_component) {
  CliqueGrid grid;
  if (!grid.build(cloud.points, tolerance_m)) return false;
  grid.join_linked_cells(tolerance_m * tolerance_m);
  const std::vector<std::size_t> root = grid.point_roots();
  constexpr std::size_t kUnseen = static_cast<std::size_t>(-1);
  std::vector<std::size_t> component_of_root(root.size(), kUnseen);
  std::vector<std::vector<std::size_t>> components;
  for (std::size_t i = 0; i < root.size(); ++i) {
    std::size_t& id = component_of_root[root[i]];
    if (id == kUnseen) {
      id = components.size();
      components.emplace_back();
    }
    components[id].push_back(i);
  }
  for (auto& component : components) on_component(component);
  return true;
}

}  // namespace

ClusterResult euclidean_clusters(const PointCloud& cloud, const ClusterParams& params) {
  if (!(params.tolerance_m > 0.0) || !std::isfinite(params.tolerance_m)) {
    throw Error("clustering: tolerance must be positive and finite, got " +
                std::to_string(params.tolerance_m));
  }
  ClusterResult result;
  const auto keep = [&](std::vector<std::size_t>& component) {
    if (component.size() < params.min_points || component.size() > params.max_points) {
      result.unclustered += component.size();
      return;
    }
    std::sort(component.begin(), component.end());
    result.clusters.push_back(component);
  };
  // The grid needs finite points; the kd-tree path handles the rest (and rejects NaN).
  const bool finite = std::all_of(cloud.points.begin(), cloud.points.end(),
                                  [](const Vec3& p) { return p.allFinite(); });
  if (cloud.points.empty() || !finite || !grow_with_grid(cloud, params.tolerance_m, keep)) {
    grow_with_kdtree(cloud, params.tolerance_m, keep);
  }
  // Seeds run in index order, so clusters arrive ordered by their lowest index; a stable sort
  // by size keeps that order among equal sizes.
  std::stable_sort(result.clusters.begin(), result.clusters.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return result;
}

}  // namespace fruitmesh
