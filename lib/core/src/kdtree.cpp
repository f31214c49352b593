#include "fruitmesh/core/kdtree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <string>
#include <utility>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh {
namespace {

// nanoflann's dataset interface over the tree's own copy of the points.
struct PointsAdaptor {
  const std::vector<Vec3>* points = nullptr;

  std::size_t kdtree_get_point_count() const { return points->size(); }
  double kdtree_get_pt(std::size_t index, std::size_t dim) const {
    return (*points)[index][static_cast<Eigen::Index>(dim)];
  }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox& /*unused*/) const {
    return false;  // let nanoflann compute it
  }
};

using Index =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointsAdaptor>,
                                        PointsAdaptor, 3, std::size_t>;

void check_query(const Vec3& query) {
  if (!query.allFinite()) throw Error("kd-tree: query point has a NaN or infinite coordinate");
}

void check_radius(double radius_m) {
  if (!(radius_m >= 0.0) || !std::isfinite(radius_m)) {
    throw Error("kd-tree: search radius must be finite and non-negative, got " +
                std::to_string(radius_m));
  }
}

// nanoflann keeps squared distances strictly below its bound; the next double up makes the
// documented test "squared distance <= radius^2".
double radius_bound(double radius_m) {
  return std::nextafter(radius_m * radius_m, std::numeric_limits<double>::infinity());
}

// nanoflann's knn comes back ordered by distance (its result set inserts in order) but leaves
// equal distances in traversal order; ordering each run of ties by index gives the documented
// (distance, index) order without a full sort.
void order_ties_by_index(Neighbors& result) {
  const std::vector<double>& d = result.squared_distances_m2;
  for (std::size_t begin = 0; begin < d.size();) {
    std::size_t end = begin + 1;
    while (end < d.size() && d[end] == d[begin]) ++end;
    if (end - begin > 1) {
      const auto first = result.indices.begin() + static_cast<std::ptrdiff_t>(begin);
      std::sort(first, first + static_cast<std::ptrdiff_t>(end - begin));
    }
    begin = end;
  }
}

// nanoflann result set that keeps only the indices within the bound, in traversal order.
class IndexResultSet {
 public:
  using DistanceType = double;
  using IndexType = std::size_t;

  IndexResultSet(double bound, std::vector<std::size_t>& out) : bound_(bound), out_(out) {
    out_.clear();
  }
  std::size_t size() const { return out_.size(); }
  bool full() const { return true; }
  double worstDist() const { return bound_; }
  bool addPoint(double distance_sq, std::size_t index) {
    if (distance_sq < bound_) out_.push_back(index);
    return true;
  }

 private:
  double bound_;
  std::vector<std::size_t>& out_;
};

// nanoflann result set holding the single nearest point found below a starting bound.
class BoundedNearestSet {
 public:
  using DistanceType = double;
  using IndexType = std::size_t;

  explicit BoundedNearestSet(double bound) : worst_(bound) {}
  std::size_t size() const { return found_ ? 1 : 0; }
  bool full() const { return true; }
  double worstDist() const { return worst_; }
  bool addPoint(double distance_sq, std::size_t index) {
    if (distance_sq < worst_) {
      worst_ = distance_sq;
      index_ = index;
      found_ = true;
    }
    return true;
  }
  bool found() const { return found_; }
  Neighbor nearest() const { return {index_, worst_}; }

 private:
  double worst_;
  std::size_t index_ = 0;
  bool found_ = false;
};

}  // namespace

// Points per leaf: smaller than nanoflann's usual 32, since the extra nodes cost less than
// the queries save (instruction counts in docs/results.md, "Measured choices in the code").
constexpr std::size_t kLeafSize = 8;

struct KdTree::Impl {
  std::vector<Vec3> points;
  PointsAdaptor adaptor;
  Index index;

  explicit Impl(std::vector<Vec3> pts)
      : points(std::move(pts)),
        adaptor{&points},
        index(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize)) {}
};

KdTree::KdTree(std::vector<Vec3> points) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw Error("kd-tree: point " + std::to_string(i) + " has a NaN or infinite coordinate");
    }
  }
  impl_ = std::make_unique<Impl>(std::move(points));
}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

std::size_t KdTree::size() const { return impl_->points.size(); }

const std::vector<Vec3>& KdTree::points() const { return impl_->points; }

Neighbors KdTree::knn(const Vec3& query, std::size_t k) const {
  Neighbors result;
  knn(query, k, result);
  return result;
}

void KdTree::knn(const Vec3& query, std::size_t k, Neighbors& out) const {
  check_query(query);
  const std::size_t count = std::min(k, size());
  out.indices.resize(count);
  out.squared_distances_m2.resize(count);
  if (count == 0) return;
  const std::size_t found = impl_->index.knnSearch(query.data(), count, out.indices.data(),
                                                   out.squared_distances_m2.data());
  out.indices.resize(found);
  out.squared_distances_m2.resize(found);
  order_ties_by_index(out);
}

Neighbors KdTree::radius(const Vec3& query, double radius_m) const {
  check_radius(radius_m);
  check_query(query);
  Neighbors result;
  if (empty()) return result;
  std::vector<std::pair<std::size_t, double>> matches;
  impl_->index.radiusSearch(query.data(), radius_bound(radius_m), matches,
                            nanoflann::SearchParams(32, 0.0F, false));
  std::sort(matches.begin(), matches.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second < b.second : a.first < b.first;
  });
  result.indices.reserve(matches.size());
  result.squared_distances_m2.reserve(matches.size());
  for (const auto& [index, distance_sq] : matches) {
    result.indices.push_back(index);
    result.squared_distances_m2.push_back(distance_sq);
  }
  return result;
}

void KdTree::radius_indices(const Vec3& query, double radius_m,
                            std::vector<std::size_t>& out) const {
  check_radius(radius_m);
  check_query(query);
  IndexResultSet matches(radius_bound(radius_m), out);
  if (empty()) return;
  impl_->index.findNeighbors(matches, query.data(), nanoflann::SearchParams(32, 0.0F, false));
}

Neighbor KdTree::nearest(const Vec3& query) const {
  if (empty()) throw Error("kd-tree: nearest-neighbour query on an empty tree");
  const Neighbors one = knn(query, 1);
  return {one.indices.front(), one.squared_distances_m2.front()};
}

bool KdTree::nearest_within(const Vec3& query, double max_distance_m, Neighbor& out) const {
  if (!(max_distance_m >= 0.0)) {
    throw Error("kd-tree: nearest_within bound must be non-negative, got " +
                std::to_string(max_distance_m));
  }
  check_query(query);
  BoundedNearestSet best(radius_bound(max_distance_m));
  if (empty()) return false;
  impl_->index.findNeighbors(best, query.data(), nanoflann::SearchParams(32, 0.0F, false));
  if (!best.found()) return false;
  out = best.nearest();
  return true;
}

NeighborLists knn_lists(const KdTree& tree, std::size_t k) {
  const std::size_t n = tree.size();
  NeighborLists lists;
  lists.k = k;
  const std::size_t width = n == 0 ? 0 : std::min(k, n - 1);
  lists.offsets.reserve(n + 1);
  lists.indices.reserve(n * width);
  lists.squared_distances_m2.reserve(n * width);
  Neighbors nb;
  for (std::size_t i = 0; i < n; ++i) {
    tree.knn(tree.points()[i], width + 1, nb);
    // Drop the point's own index wherever it is; with duplicates it may not come first, and
    // if ties push it out of the k + 1, drop the farthest instead (a tie at distance 0).
    std::size_t skip = nb.size() - 1;
    for (std::size_t j = 0; j < nb.size(); ++j) {
      if (nb.indices[j] == i) {
        skip = j;
        break;
      }
    }
    for (std::size_t j = 0; j < nb.size(); ++j) {
      if (j == skip) continue;
      lists.indices.push_back(nb.indices[j]);
      lists.squared_distances_m2.push_back(nb.squared_distances_m2[j]);
    }
    lists.offsets.push_back(lists.indices.size());
  }
  return lists;
}

NeighborLists restrict_lists(const NeighborLists& lists, const std::vector<std::size_t>& subset) {
  constexpr std::size_t kAbsent = static_cast<std::size_t>(-1);
  std::vector<std::size_t> position(lists.size(), kAbsent);
  std::size_t capacity = 0;  // the subset's rows hold at most this many entries
  for (std::size_t s = 0; s < subset.size(); ++s) {
    if (subset[s] >= lists.size() || position[subset[s]] != kAbsent) {
      throw Error("restrict_lists: subset index " + std::to_string(subset[s]) +
                  " is out of range or repeated");
    }
    position[subset[s]] = s;
    capacity += lists.row_end(subset[s]) - lists.row_begin(subset[s]);
  }
  NeighborLists out;
  out.k = lists.k;
  out.offsets.resize(subset.size() + 1);
  out.indices.resize(capacity);
  out.squared_distances_m2.resize(capacity);
  // Written through indices into storage sized once, then cut to what was kept.
  std::size_t at = 0;
  for (std::size_t s = 0; s < subset.size(); ++s) {
    const std::size_t i = subset[s];
    for (std::size_t j = lists.row_begin(i); j < lists.row_end(i); ++j) {
      const std::size_t renumbered = position[lists.indices[j]];
      out.indices[at] = renumbered;
      out.squared_distances_m2[at] = lists.squared_distances_m2[j];
      at += renumbered != kAbsent;
    }
    out.offsets[s + 1] = at;
  }
  out.indices.resize(at);
  out.squared_distances_m2.resize(at);
  return out;
}

}  // namespace fruitmesh
