// knn_lists over a uniform grid: the all-points k-nearest search of a surface scan without a
// tree. A kd-tree answers each query alone, descending and backtracking, and keeps its best k
// by insertion; here the points of one cell share one candidate set (the 27 cells around it),
// a candidate set proves itself complete for every point whose k-th neighbour lies nearer than
// the set's boundary, and the k nearest are picked by a counting sort on squared distance.
// bench/bench_pipeline compares it with the tree (BM_NeighborListsGrid, BM_NeighborListsTree).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "fruitmesh/core/cell_key.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/kdtree.hpp"

namespace fruitmesh {
namespace {

// Below this many points per row wanted, a tree is as fast and the grid's set-up dominates.
constexpr std::size_t kMinPointsPerRow = 4;

// Points whose k-th neighbour distance is sampled to size the cells, spread by index, and the
// most points each is compared with: a larger set is subsampled evenly, and its k-th nearest
// estimated by the nearest of matching rank in the subsample.
constexpr std::size_t kSampleCount = 16;
constexpr std::size_t kSampleReference = 512;

// Cell side over the sampled median k-th neighbour distance. The 27 cells around a point
// prove its neighbourhood complete to at least one side's width, so a wider cell sends fewer
// points to the slower searches and hands each point more candidates; 1.4 lies in the flat
// middle of the measured range (docs/results.md, "Speed").
constexpr double kCellPerKthDistance = 1.4;

// A point's own first filter keeps candidates within this factor (squared: 1.3, about 14% in
// distance) of the previous point's k-th squared distance: neighbouring points of one cell
// see nearly the same density, and a tight filter leaves the selection few candidates. When
// it keeps too few, the point is filtered again at its proven radius, so the factor sets only
// speed, never the result.
constexpr double kHintGrowth = 1.3;

// Rings of cells searched: ring 1 is the 27-cell block, ring 2 the 125-cell block, each
// gathered once for the points of a cell it is needed for. Ring 1 proves most points of a
// surface scan, ring 2 most of the rest (the thin edges of the scan).
constexpr int kMaxRing = 2;

// The strays no ring proves are compared with every point when there are at most this many,
// a kd-tree over all of them costing about as much as 30 such searches.
constexpr std::size_t kMaxBruteForceQueries = 32;

// Cells per axis at most: keys take 21 bits per axis. A sparser grid (a far outlier in a
// dense scan) goes to the tree instead.
constexpr double kMaxCellsPerAxis = 1 << 20;

// Buckets of the counting sort on squared distance within the filter radius: on a surface
// the count of points within a radius grows as its square, so buckets of equal squared width
// hold about equal numbers; 64 leaves most of them with zero or one of the 25-60 candidates.
constexpr int kBuckets = 64;

// The buckets up to the one holding the last rank wanted are finished by insertion, cheap on
// a nearly sorted run; a longer run (duplicates crowding one bucket, or a search of every
// point) is selected and sorted outright.
constexpr std::size_t kMaxInsertionRun = 128;

// A cell's walls are placed by rounding (p - lo) / side and lo + c side, so a point within a
// few ulps of the coordinates' magnitude of a wall may be binned either side. Proven radii are
// shrunk by this fraction of that magnitude, 1e4 times the rounding, so a point binned outside
// a block is never one that the block's radius claims to hold.
constexpr double kWallMarginRel = 1e-12;

struct Candidate {
  double squared_distance_m2;
  std::uint32_t index;
};

bool nearer(const Candidate& a, const Candidate& b) {
  return a.squared_distance_m2 < b.squared_distance_m2 ||
         (a.squared_distance_m2 == b.squared_distance_m2 && a.index < b.index);
}

// The candidate points gathered from a block of cells, coordinates apart so the distance
// loop streams through them.
struct CandidateSet {
  std::vector<double> x, y, z;
  std::vector<std::uint32_t> index;

  void clear() {
    x.clear();
    y.clear();
    z.clear();
    index.clear();
  }
  std::size_t size() const { return index.size(); }
};

// The points binned into cubes of one side, cells sorted by key, each cell's points
// contiguous.
class Grid {
 public:
  // Empty when the grid would need more than kMaxCellsPerAxis cells along an axis.
  static std::optional<Grid> build(const std::vector<Vec3>& points, double side) {
    Grid grid;
    grid.side_ = side;
    Vec3 lo = points.front(), hi = points.front();
    for (const Vec3& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    grid.lo_ = lo;
    for (int a = 0; a < 3; ++a) {
      const double cells = std::floor((hi[a] - lo[a]) / side) + 1;
      if (!(cells <= kMaxCellsPerAxis)) return std::nullopt;
      grid.cells_[a] = static_cast<std::int64_t>(cells);
    }
    grid.margin_ = kWallMarginRel * std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());

    const std::size_t n = points.size();
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(n);
    for (std::size_t i = 0; i < n; ++i) {
      keyed[i] = {grid.key(grid.cell_of(points[i])), static_cast<std::uint32_t>(i)};
    }
    std::sort(keyed.begin(), keyed.end());
    grid.x_.resize(n);
    grid.y_.resize(n);
    grid.z_.resize(n);
    grid.index_.resize(n);
    grid.cell_of_slot_.resize(n);
    for (std::size_t s = 0; s < n; ++s) {
      const auto [key, i] = keyed[s];
      if (grid.cell_key_.empty() || grid.cell_key_.back() != key) {
        grid.cell_key_.push_back(key);
        grid.cell_begin_.push_back(static_cast<std::uint32_t>(s));
      }
      grid.cell_of_slot_[s] = static_cast<std::uint32_t>(grid.cell_key_.size() - 1);
      grid.x_[s] = points[i].x();
      grid.y_[s] = points[i].y();
      grid.z_[s] = points[i].z();
      grid.index_[s] = i;
    }
    grid.cell_begin_.push_back(static_cast<std::uint32_t>(n));
    return grid;
  }

  using Cell = std::array<std::int64_t, 3>;

  Vec3 point(std::uint32_t slot) const { return {x_[slot], y_[slot], z_[slot]}; }
  std::uint32_t index(std::uint32_t slot) const { return index_[slot]; }
  // Slots are numbered cell by cell, so the slots of one cell are consecutive.
  std::uint32_t cell_of_slot(std::uint32_t slot) const { return cell_of_slot_[slot]; }
  Cell cell(std::size_t c) const { return unkey(cell_key_[c]); }

  // Every point, as candidates.
  void gather_all(CandidateSet& out) const {
    out.x = x_;
    out.y = y_;
    out.z = z_;
    out.index = index_;
  }

  // Appends the points of the cells within `ring` of `c` (a (2 ring + 1)^3 block, clipped to
  // the grid) to `out`.
  void gather(const Cell& c, int ring, CandidateSet& out) const {
    const std::int64_t z_first = std::max<std::int64_t>(c[2] - ring, 0);
    const std::int64_t z_last = std::min<std::int64_t>(c[2] + ring, cells_[2] - 1);
    for (std::int64_t x = std::max<std::int64_t>(c[0] - ring, 0);
         x <= std::min<std::int64_t>(c[0] + ring, cells_[0] - 1); ++x) {
      for (std::int64_t y = std::max<std::int64_t>(c[1] - ring, 0);
           y <= std::min<std::int64_t>(c[1] + ring, cells_[1] - 1); ++y) {
        // The cells (x, y, z_first .. z_last) have consecutive keys.
        const std::uint64_t last = key({x, y, z_last});
        auto it = std::lower_bound(cell_key_.begin(), cell_key_.end(), key({x, y, z_first}));
        for (; it != cell_key_.end() && *it <= last; ++it) {
          const std::size_t cell = static_cast<std::size_t>(it - cell_key_.begin());
          for (std::uint32_t s = cell_begin_[cell]; s < cell_begin_[cell + 1]; ++s) {
            out.x.push_back(x_[s]);
            out.y.push_back(y_[s]);
            out.z.push_back(z_[s]);
            out.index.push_back(index_[s]);
          }
        }
      }
    }
  }

  // The squared radius around p that the block within `ring` of cell c is proven to hold
  // whole: the distance to its nearest wall, a wall at the grid's edge being no wall at all;
  // -1 when nothing is proven.
  double proven_squared_radius(const Vec3& p, const Cell& c, int ring) const {
    double radius = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (c[a] - ring > 0) {
        radius = std::min(radius, p[a] - (lo_[a] + static_cast<double>(c[a] - ring) * side_));
      }
      if (c[a] + ring < cells_[a] - 1) {
        radius = std::min(radius, lo_[a] + static_cast<double>(c[a] + ring + 1) * side_ - p[a]);
      }
    }
    if (radius == std::numeric_limits<double>::infinity()) return radius;  // no wall at all
    radius -= margin_;
    // A square that underflows or overflows would compare points outside the block as inside
    // (their squared distances round the same way): nothing is proven then, and the point
    // goes to the wider searches.
    const double squared = radius * radius;
    return radius > 0 && squared >= std::numeric_limits<double>::min() &&
                   squared < std::numeric_limits<double>::infinity()
               ? squared
               : -1.0;
  }

 private:
  Cell cell_of(const Vec3& p) const {
    Cell c;
    for (int a = 0; a < 3; ++a) {
      c[a] = std::clamp(static_cast<std::int64_t>((p[a] - lo_[a]) / side_), std::int64_t{0},
                        cells_[a] - 1);
    }
    return c;
  }

  std::uint64_t key(const Cell& c) const {
    return pack_cell_key(static_cast<std::uint64_t>(c[0]), static_cast<std::uint64_t>(c[1]),
                         static_cast<std::uint64_t>(c[2]));
  }
  static Cell unkey(std::uint64_t key) { return unpack_cell_key(key); }

  double side_ = 0;
  double margin_ = 0;
  Vec3 lo_ = Vec3::Zero();
  std::array<std::int64_t, 3> cells_{};
  std::vector<std::uint64_t> cell_key_;    // increasing
  std::vector<std::uint32_t> cell_begin_;  // first slot of each cell, then n
  std::vector<double> x_, y_, z_;          // points in cell order
  std::vector<std::uint32_t> index_;       // their indices in the input
  std::vector<std::uint32_t> cell_of_slot_;
};

// The `want` nearest candidates of a query, nearest first (ties by index), among those within
// a limit; scratch storage reused across queries.
class Selector {
 public:
  // The squared distances from q to every candidate, for the select() calls that follow.
  void measure(const Vec3& q, const CandidateSet& set) {
    const std::size_t n = set.size();
    squared_.resize(n);
    index_ = set.index.data();
    // Distances as the kd-tree and brute force sum them, dx^2 + dy^2 + dz^2.
    for (std::size_t j = 0; j < n; ++j) {
      const double dx = q.x() - set.x[j], dy = q.y() - set.y[j], dz = q.z() - set.z[j];
      squared_[j] = dx * dx + dy * dy + dz * dz;
    }
  }

  // The want nearest of the measured candidates within sqrt(limit_m2) of the query into
  // chosen(); false when fewer than `want` lie there.
  bool select(double limit_m2, std::size_t want) {
    const std::size_t n = squared_.size();
    within_.resize(n);
    std::size_t m = 0;
    for (std::size_t j = 0; j < n; ++j) {
      within_[m] = {squared_[j], index_[j]};
      m += squared_[j] <= limit_m2;
    }
    if (m < want) return false;
    within_.resize(m);
    counting_sort(limit_m2, want);
    return true;
  }

  // The selection of the last successful select(), nearest first.
  const std::vector<Candidate>& chosen() const { return chosen_; }

 private:
  // Sorts within_ by squared distance into buckets of equal squared width, then finishes the
  // buckets up to the one holding rank want - 1, and keeps the first `want` in chosen_.
  void counting_sort(double limit_m2, std::size_t want) {
    const std::size_t m = within_.size();
    std::array<std::uint32_t, kBuckets + 1> bucket_end{};
    const double scale = limit_m2 > 0 ? kBuckets / limit_m2 : 0.0;
    bucket_.resize(m);
    for (std::size_t j = 0; j < m; ++j) {
      const double position = within_[j].squared_distance_m2 * scale;
      // A zero limit gives a zero scale: every candidate in bucket 0. A limit so small that
      // the scale overflows makes every position infinite or NaN: all in the last bucket.
      // Either way one bucket holds them all, and it is sorted whole below.
      const int b = position < kBuckets ? static_cast<int>(position) : kBuckets - 1;
      bucket_[j] = static_cast<std::uint8_t>(b);
      ++bucket_end[static_cast<std::size_t>(b) + 1];
    }
    for (int b = 0; b < kBuckets; ++b) bucket_end[b + 1] += bucket_end[b];
    chosen_.resize(m);
    for (std::size_t j = 0; j < m; ++j) chosen_[bucket_end[bucket_[j]]++] = within_[j];
    // bucket_end[b] now ends bucket b: order the buckets up to the one holding rank want - 1.
    std::size_t sorted_end = m;
    for (int b = 0; b < kBuckets; ++b) {
      if (bucket_end[b] >= want) {
        sorted_end = bucket_end[b];
        break;
      }
    }
    if (sorted_end > kMaxInsertionRun) {
      const auto first = chosen_.begin(), wanted = first + static_cast<std::ptrdiff_t>(want);
      std::nth_element(first, wanted - 1, first + static_cast<std::ptrdiff_t>(sorted_end), nearer);
      std::sort(first, wanted, nearer);
    } else {
      for (std::size_t j = 1; j < sorted_end; ++j) {
        const Candidate c = chosen_[j];
        std::size_t l = j;
        for (; l > 0 && nearer(c, chosen_[l - 1]); --l) chosen_[l] = chosen_[l - 1];
        chosen_[l] = c;
      }
    }
    chosen_.resize(want);
  }

  std::vector<double> squared_;
  const std::uint32_t* index_ = nullptr;  // the measured set's indices
  std::vector<Candidate> within_, chosen_;
  std::vector<std::uint8_t> bucket_;
};

// The median over a sample of points of the squared distance to their `want`-th nearest point
// (themselves included, so the k-th other), by brute force against an even subsample of at
// most kSampleReference points, where the rank scales down with the subsample. Only the cells'
// size rests on it, never a result.
double sampled_kth_squared_distance(const std::vector<Vec3>& points, std::size_t want) {
  const std::size_t n = points.size();
  const std::size_t samples = std::min(kSampleCount, n);
  const std::size_t stride = (n + kSampleReference - 1) / kSampleReference;
  const std::size_t rank = std::max<std::size_t>(1, want / stride);  // 1: the sample itself
  std::vector<double> squared, kth;
  squared.reserve(n / stride + 1);
  for (std::size_t s = 0; s < samples; ++s) {
    const Vec3& q = points[s * n / samples];
    squared.clear();
    for (std::size_t j = 0; j < n; j += stride) {
      const double dx = q.x() - points[j].x(), dy = q.y() - points[j].y(),
                   dz = q.z() - points[j].z();
      squared.push_back(dx * dx + dy * dy + dz * dz);
    }
    const auto at =
        squared.begin() + static_cast<std::ptrdiff_t>(std::min(rank, squared.size()) - 1);
    std::nth_element(squared.begin(), at, squared.end());
    kth.push_back(*at);
  }
  const auto middle = kth.begin() + static_cast<std::ptrdiff_t>(kth.size() / 2);
  std::nth_element(kth.begin(), middle, kth.end());
  return *middle;
}

// Writes `chosen` (the point's want = width + 1 nearest, itself among them unless more than
// width duplicates of it have lower indices) into row i, without i itself.
void write_row(std::uint32_t i, const std::vector<Candidate>& chosen, std::size_t width,
               NeighborLists& lists) {
  std::size_t skip = width;  // i not among them: drop the farthest, a duplicate at distance 0
  for (std::size_t j = 0; j <= width; ++j) {
    if (chosen[j].index == i) {
      skip = j;
      break;
    }
  }
  std::size_t at = static_cast<std::size_t>(i) * width;
  for (std::size_t j = 0; j <= width; ++j) {
    if (j == skip) continue;
    lists.indices[at] = chosen[j].index;
    lists.squared_distances_m2[at] = chosen[j].squared_distance_m2;
    ++at;
  }
}

void check_finite(const std::vector<Vec3>& points) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw Error("neighbour lists: point " + std::to_string(i) +
                  " has a NaN or infinite coordinate");
    }
  }
}

}  // namespace

NeighborLists knn_lists(const std::vector<Vec3>& points, std::size_t k) {
  check_finite(points);
  const std::size_t n = points.size();
  const std::size_t width = n == 0 ? 0 : std::min(k, n - 1);
  const std::size_t want = width + 1;
  if (width == 0 || n < kMinPointsPerRow * want || n > std::numeric_limits<std::uint32_t>::max()) {
    return knn_lists(KdTree(points), k);
  }
  const double side = kCellPerKthDistance * std::sqrt(sampled_kth_squared_distance(points, want));
  // A sample of coincident points sizes no cell.
  std::optional<Grid> built = side > 0 ? Grid::build(points, side) : std::nullopt;
  if (!built) return knn_lists(KdTree(points), k);
  const Grid& grid = *built;

  NeighborLists lists;
  lists.k = k;
  lists.offsets.resize(n + 1);
  for (std::size_t i = 0; i <= n; ++i) lists.offsets[i] = i * width;
  lists.indices.resize(n * width);
  lists.squared_distances_m2.resize(n * width);

  // Ring by ring, the points not yet proven; a cell's points share the block around it.
  std::vector<std::uint32_t> pending(n), unproven;
  for (std::uint32_t s = 0; s < n; ++s) pending[s] = s;
  CandidateSet block;
  Selector selector;
  double hint_m2 = side * side;
  for (int ring = 1; ring <= kMaxRing && !pending.empty(); ++ring) {
    unproven.clear();
    std::uint32_t gathered = std::numeric_limits<std::uint32_t>::max();
    Grid::Cell cell{};
    for (const std::uint32_t s : pending) {
      if (grid.cell_of_slot(s) != gathered) {
        gathered = grid.cell_of_slot(s);
        cell = grid.cell(gathered);
        block.clear();
        grid.gather(cell, ring, block);
      }
      const Vec3 p = grid.point(s);
      const double proven_m2 = grid.proven_squared_radius(p, cell, ring);
      selector.measure(p, block);
      const bool found = (hint_m2 < proven_m2 && selector.select(hint_m2, want)) ||
                         selector.select(proven_m2, want);
      if (!found) {
        unproven.push_back(s);
        continue;
      }
      write_row(grid.index(s), selector.chosen(), width, lists);
      hint_m2 = kHintGrowth * selector.chosen().back().squared_distance_m2;
    }
    pending.swap(unproven);
  }
  if (pending.empty()) return lists;

  // Strays: every point is a candidate, or the tree answers.
  if (pending.size() <= kMaxBruteForceQueries) {
    grid.gather_all(block);
    for (const std::uint32_t s : pending) {
      selector.measure(grid.point(s), block);
      selector.select(std::numeric_limits<double>::infinity(), want);
      write_row(grid.index(s), selector.chosen(), width, lists);
    }
    return lists;
  }
  const KdTree tree(points);
  Neighbors nearest;
  std::vector<Candidate> from_tree;
  for (const std::uint32_t s : pending) {
    tree.knn(grid.point(s), want, nearest);
    from_tree.clear();
    for (std::size_t j = 0; j < nearest.size(); ++j) {
      from_tree.push_back(
          {nearest.squared_distances_m2[j], static_cast<std::uint32_t>(nearest.indices[j])});
    }
    write_row(grid.index(s), from_tree, width, lists);
  }
  return lists;
}

}  // namespace fruitmesh
