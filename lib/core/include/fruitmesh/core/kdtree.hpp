#pragma once
/// \file
/// KdTree: exact nearest-neighbour queries over a fixed set of 3-D points (nanoflann inside,
/// kept out of this header). Build once, query many times; the tree owns a copy of its points.

#include <cstddef>
#include <memory>
#include <vector>

#include "fruitmesh/core/types.hpp"

namespace fruitmesh {

/// One neighbour: an index into the tree's points and its squared distance to the query.
struct Neighbor {
  std::size_t index = 0;             ///< into KdTree::points()
  double squared_distance_m2 = 0.0;  ///< squared Euclidean distance, m^2
};

/// Neighbours of one query, nearest first; equal distances are ordered by index.
struct Neighbors {
  std::vector<std::size_t> indices;          ///< into KdTree::points()
  std::vector<double> squared_distances_m2;  ///< same length as indices, non-decreasing, m^2

  std::size_t size() const { return indices.size(); }
  bool empty() const { return indices.empty(); }
};

/// A static kd-tree. The constructor takes the points by value (move a vector in to avoid the
/// copy), so the tree stays valid whatever happens to the caller's cloud. Queries are const and
/// may run concurrently. Distances are exact (no approximation factor). A query point with a
/// NaN or infinite coordinate throws Error. A moved-from tree may only be assigned or destroyed.
class KdTree {
 public:
  /// Builds the tree; O(N log N). An empty set is allowed (every query then finds nothing).
  /// Throws Error if a coordinate is NaN or infinite.
  explicit KdTree(std::vector<Vec3> points);
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  std::size_t size() const;
  bool empty() const { return size() == 0; }
  const std::vector<Vec3>& points() const;

  /// The min(k, size()) points nearest the query, nearest first. Which of several points at
  /// exactly the k-th distance is returned is unspecified; the distances are not.
  Neighbors knn(const Vec3& query, std::size_t k) const;

  /// knn(query, k) written into `out`, whose storage is reused: the same neighbours in the
  /// same order, with no allocation once `out` has held k of them. For loops over many queries.
  void knn(const Vec3& query, std::size_t k, Neighbors& out) const;

  /// Every point whose squared distance to the query is <= radius_m^2, nearest first.
  /// Throws Error if radius_m is negative or not finite.
  Neighbors radius(const Vec3& query, double radius_m) const;

  /// The indices of radius(query, radius_m), in no particular order, written into `out`, whose
  /// storage is reused. It skips radius()'s sort and allocations, for callers that need only
  /// the set (region growing). Throws as radius() does.
  void radius_indices(const Vec3& query, double radius_m, std::vector<std::size_t>& out) const;

  /// A nearest point (which one of several at the same distance is unspecified).
  /// Throws Error if the tree is empty.
  Neighbor nearest(const Vec3& query) const;

  /// The nearest point at squared distance <= max_distance_m^2, written into `out`; false
  /// (and `out` untouched) when there is none. The bound prunes the search from the start, so
  /// a query far from every point costs a few node visits instead of a full descent: for
  /// gated matching (ICP pairs, "is this point explained"). Which of several points at the
  /// same distance is unspecified. +infinity means no bound; a negative or NaN bound throws Error.
  bool nearest_within(const Vec3& query, double max_distance_m, Neighbor& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The k nearest other points of every point of a set, row by row (compressed rows): row i
/// lists point i's neighbours nearest first, without i itself. Computed once, it serves every
/// stage that asks for neighbourhoods of the same points (outlier removal, normals, smoothing).
struct NeighborLists {
  std::size_t k = 0;                         ///< neighbours asked per point; rows may be shorter
  std::vector<std::size_t> offsets{0};       ///< row i is [offsets[i], offsets[i + 1])
  std::vector<std::size_t> indices;          ///< neighbour indices, row after row
  std::vector<double> squared_distances_m2;  ///< their squared distances, m^2

  std::size_t size() const { return offsets.size() - 1; }
  std::size_t row_begin(std::size_t i) const { return offsets[i]; }
  std::size_t row_end(std::size_t i) const { return offsets[i + 1]; }
};

/// For every point of `tree`, its min(k, size() - 1) nearest other points. A point is dropped
/// from its own row by index, so exact duplicates of it stay (at distance 0).
NeighborLists knn_lists(const KdTree& tree, std::size_t k);

/// The same lists for a set of points without a tree, in half the time on a surface scan: the
/// same rows, nearest first with ties ordered by index, up to which of several points tied at
/// the k-th distance a row keeps. The points are binned into cubes about the k-th neighbour
/// distance wide, and the points of a cube share the 27 cubes around them as candidates; a
/// point whose neighbours that block cannot prove complete searches the 125 cubes around it,
/// and the few left after that search every point (or a kd-tree, when they are many).
/// Throws Error for a NaN or infinite coordinate.
NeighborLists knn_lists(const std::vector<Vec3>& points, std::size_t k);

/// The rows of the points `subset` (distinct indices into `lists`), each keeping only the
/// neighbours that are in `subset`, renumbered to positions in `subset`; k is kept. For a stage
/// that runs on the survivors of another: their neighbourhoods are the survivors among the
/// original k nearest. Throws Error for an index out of range or repeated.
NeighborLists restrict_lists(const NeighborLists& lists, const std::vector<std::size_t>& subset);

}  // namespace fruitmesh
