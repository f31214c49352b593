#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/kdtree.hpp"

namespace fruitmesh {
namespace {

// The tree and the brute force both sum dx^2 + dy^2 + dz^2 in that order, so distances agree
// to the last bit; this margin only absorbs a compiler that contracts the sum into FMAs.
constexpr double kDistanceRelTol = 1e-14;

double squared_distance(const Vec3& a, const Vec3& b) {
  const double dx = a.x() - b.x(), dy = a.y() - b.y(), dz = a.z() - b.z();
  return dx * dx + dy * dy + dz * dz;
}

bool same_distance(double a, double b) {
  return std::abs(a - b) <= kDistanceRelTol * std::max({a, b, 1e-300});
}

// All (distance, index) pairs sorted: the slow, obvious answer.
std::vector<std::pair<double, std::size_t>> brute_force(const std::vector<Vec3>& points,
                                                        const Vec3& q) {
  std::vector<std::pair<double, std::size_t>> all;
  for (std::size_t i = 0; i < points.size(); ++i)
    all.emplace_back(squared_distance(points[i], q), i);
  std::sort(all.begin(), all.end());
  return all;
}

// knn must return min(k, N) distinct indices whose true distances are the k smallest, in
// non-decreasing order with index order among ties; every point strictly nearer than the
// k-th distance must be among them (the only freedom is which ties at the k-th distance).
void expect_knn_matches(const KdTree& tree, const Vec3& q, std::size_t k) {
  const auto truth = brute_force(tree.points(), q);
  const Neighbors got = tree.knn(q, k);
  const std::size_t expected = std::min(k, truth.size());
  ASSERT_EQ(got.size(), expected);
  ASSERT_EQ(got.squared_distances_m2.size(), expected);
  std::vector<std::size_t> seen;
  for (std::size_t j = 0; j < expected; ++j) {
    EXPECT_TRUE(same_distance(got.squared_distances_m2[j], truth[j].first))
        << "rank " << j << ": " << got.squared_distances_m2[j] << " vs " << truth[j].first;
    EXPECT_TRUE(same_distance(got.squared_distances_m2[j],
                              squared_distance(tree.points()[got.indices[j]], q)));
    if (j > 0) {
      EXPECT_LE(got.squared_distances_m2[j - 1], got.squared_distances_m2[j]);
      if (got.squared_distances_m2[j - 1] == got.squared_distances_m2[j]) {
        EXPECT_LT(got.indices[j - 1], got.indices[j]);
      }
    }
    seen.push_back(got.indices[j]);
  }
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(std::adjacent_find(seen.begin(), seen.end()), seen.end()) << "duplicate index";
  if (expected == 0) return;
  const double kth = got.squared_distances_m2.back();
  for (const auto& [d, i] : truth) {
    if (d >= kth) break;
    EXPECT_TRUE(std::binary_search(seen.begin(), seen.end(), i)) << "missed point " << i;
  }
}

// radius must return exactly the points with squared distance <= r^2, sorted like knn.
void expect_radius_matches(const KdTree& tree, const Vec3& q, double r) {
  std::vector<std::size_t> truth;
  for (const auto& [d, i] : brute_force(tree.points(), q)) {
    if (d <= r * r) truth.push_back(i);
  }
  const Neighbors got = tree.radius(q, r);
  EXPECT_EQ(got.indices, truth) << "radius " << r;
}

// The buffer-reusing knn must give exactly what knn gives, whatever the buffer held before.
void expect_knn_into_matches(const KdTree& tree, const Vec3& q, std::size_t k, Neighbors& buffer) {
  const Neighbors fresh = tree.knn(q, k);
  tree.knn(q, k, buffer);
  EXPECT_EQ(buffer.indices, fresh.indices) << "k " << k;
  EXPECT_EQ(buffer.squared_distances_m2, fresh.squared_distances_m2) << "k " << k;
}

// radius_indices must hold exactly radius()'s indices, in any order, and nothing stale.
void expect_radius_indices_matches(const KdTree& tree, const Vec3& q, double r,
                                   std::vector<std::size_t>& buffer) {
  std::vector<std::size_t> truth = tree.radius(q, r).indices;
  tree.radius_indices(q, r, buffer);
  std::vector<std::size_t> got = buffer;
  std::sort(truth.begin(), truth.end());
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, truth) << "radius " << r;
}

void expect_nearest_matches(const KdTree& tree, const Vec3& q) {
  const auto truth = brute_force(tree.points(), q);
  const Neighbor got = tree.nearest(q);
  EXPECT_TRUE(same_distance(got.squared_distance_m2, truth.front().first));
  EXPECT_TRUE(same_distance(squared_distance(tree.points()[got.index], q), truth.front().first));
}

// nearest_within against brute force: found exactly when the nearest distance is within the
// bound (the same <= test as radius()), and then at the nearest distance.
void expect_nearest_within_matches(const KdTree& tree, const Vec3& q, double bound) {
  const auto truth = brute_force(tree.points(), q);
  Neighbor got{12345, -1.0};
  const bool found = tree.nearest_within(q, bound, got);
  EXPECT_EQ(found, truth.front().first <= bound * bound) << "bound " << bound;
  if (found) {
    EXPECT_TRUE(same_distance(got.squared_distance_m2, truth.front().first));
    EXPECT_TRUE(same_distance(squared_distance(tree.points()[got.index], q), truth.front().first));
  } else {
    EXPECT_EQ(got.index, 12345u);  // untouched
  }
}

void check_all(const std::vector<Vec3>& points, std::uint64_t seed, double query_spread,
               const std::vector<double>& radii) {
  const KdTree tree(points);
  ASSERT_EQ(tree.size(), points.size());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-query_spread, query_spread);
  std::vector<Vec3> queries;
  for (int i = 0; i < 20; ++i) queries.emplace_back(u(rng), u(rng), u(rng));
  for (std::size_t i = 0; i < points.size(); i += std::max<std::size_t>(1, points.size() / 10)) {
    queries.push_back(points[i]);  // queries on data points: distance 0 and ties
  }
  // Reused across every query, so each call starts from the previous call's contents.
  Neighbors knn_buffer;
  std::vector<std::size_t> radius_buffer;
  for (const Vec3& q : queries) {
    for (std::size_t k : {std::size_t{1}, std::size_t{2}, std::size_t{7}, std::size_t{32},
                          points.size(), points.size() + 5}) {
      expect_knn_matches(tree, q, k);
      expect_knn_into_matches(tree, q, k, knn_buffer);
    }
    for (double r : radii) {
      expect_radius_matches(tree, q, r);
      expect_radius_indices_matches(tree, q, r, radius_buffer);
      expect_nearest_within_matches(tree, q, r);
    }
    expect_nearest_within_matches(tree, q, std::numeric_limits<double>::infinity());
    expect_nearest_matches(tree, q);
  }
}

TEST(KdTree, UniformCubeMatchesBruteForce) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  std::vector<Vec3> points;
  for (int i = 0; i < 2000; ++i) points.emplace_back(u(rng), u(rng), u(rng));
  check_all(points, 2, 0.12, {0.0, 0.005, 0.02, 0.08, 1.0});
}

TEST(KdTree, HeavyDuplicatesMatchBruteForce) {
  // Five distinct positions, each repeated 60 times, shuffled: every query has big ties.
  std::vector<Vec3> distinct = {
      {0, 0, 0}, {0.01, 0, 0}, {0, 0.01, 0}, {0.01, 0.01, 0.01}, {-0.02, 0.005, 0.0}};
  std::vector<Vec3> points;
  for (int rep = 0; rep < 60; ++rep) points.insert(points.end(), distinct.begin(), distinct.end());
  std::shuffle(points.begin(), points.end(), std::mt19937_64(3));
  check_all(points, 4, 0.03, {0.0, 0.01, 0.0141, 0.05});
}

TEST(KdTree, CollinearPointsMatchBruteForce) {
  // Points on one line (a tree split axis has zero spread), evenly spaced so distances tie.
  std::vector<Vec3> points;
  const Vec3 dir = Vec3(1, 2, -0.5).normalized();
  for (int i = 0; i < 500; ++i) points.push_back(0.001 * i * dir);
  check_all(points, 5, 0.3, {0.0, 0.001, 0.0105, 0.2});
}

TEST(KdTree, TightClustersFarApartMatchBruteForce) {
  // Micrometre clusters a metre apart: a bounding box far larger than the point spacing.
  std::mt19937_64 rng(6);
  std::normal_distribution<double> g(0.0, 1e-6);
  std::vector<Vec3> points;
  const std::vector<Vec3> centres = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  for (const Vec3& c : centres) {
    for (int i = 0; i < 200; ++i) points.push_back(c + Vec3(g(rng), g(rng), g(rng)));
  }
  check_all(points, 7, 1.2, {1e-7, 2e-6, 1e-5, 1.0, 1.5});
}

TEST(KdTree, IntegerGridRadiusIncludesPointsExactlyAtTheRadius) {
  // Squared distances on a unit grid are exact integers, so r = 1, sqrt(2) ties are exact.
  std::vector<Vec3> points;
  for (int x = 0; x < 6; ++x)
    for (int y = 0; y < 6; ++y)
      for (int z = 0; z < 6; ++z) points.emplace_back(x, y, z);
  const KdTree tree(points);
  const Neighbors one = tree.radius(Vec3(2, 2, 2), 1.0);
  EXPECT_EQ(one.size(), 7u);  // the point and its 6 face neighbours
  EXPECT_EQ(tree.radius(Vec3(2, 2, 2), 0.999).size(), 1u);
  expect_radius_matches(tree, Vec3(2, 2, 2), std::sqrt(2.0));
  expect_radius_matches(tree, Vec3(0.5, 0.5, 0.5), std::sqrt(0.75));
  check_all(points, 8, 6.0, {0.0, 1.0, 1.5, 2.0});
}

TEST(KdTree, SinglePoint) {
  const KdTree tree({Vec3(0.1, 0.2, 0.3)});
  const Neighbors nb = tree.knn(Vec3::Zero(), 10);
  ASSERT_EQ(nb.size(), 1u);
  EXPECT_EQ(nb.indices[0], 0u);
  EXPECT_DOUBLE_EQ(nb.squared_distances_m2[0], 0.14);
  EXPECT_EQ(tree.radius(Vec3::Zero(), 0.37).size(), 0u);  // sqrt(0.14) = 0.374
  EXPECT_EQ(tree.radius(Vec3::Zero(), 0.38).size(), 1u);
  EXPECT_EQ(tree.nearest(Vec3(5, 5, 5)).index, 0u);
}

TEST(KdTree, EmptyTreeFindsNothingAndNearestThrows) {
  const KdTree tree(std::vector<Vec3>{});
  EXPECT_TRUE(tree.empty());
  EXPECT_TRUE(tree.knn(Vec3::Zero(), 3).empty());
  EXPECT_TRUE(tree.radius(Vec3::Zero(), 1.0).empty());
  EXPECT_THROW(tree.nearest(Vec3::Zero()), Error);
  Neighbor none;
  EXPECT_FALSE(tree.nearest_within(Vec3::Zero(), 1.0, none));
  // The buffer-reusing queries clear what their buffers held.
  Neighbors stale;
  stale.indices = {4, 5};
  stale.squared_distances_m2 = {1.0, 2.0};
  tree.knn(Vec3::Zero(), 3, stale);
  EXPECT_TRUE(stale.empty());
  EXPECT_TRUE(stale.squared_distances_m2.empty());
  std::vector<std::size_t> indices = {7, 8};
  tree.radius_indices(Vec3::Zero(), 1.0, indices);
  EXPECT_TRUE(indices.empty());
}

TEST(KdTree, TiedNeighboursComeInIndexOrder) {
  // A query at the centre of a cube of 8 corners listed in scrambled order, plus the centre
  // itself: 8 exact ties at squared distance 3, which come back by increasing index.
  std::vector<Vec3> points;
  for (int corner : {5, 2, 7, 0, 3, 6, 1, 4}) {
    points.emplace_back(corner & 1 ? 1.0 : -1.0, corner & 2 ? 1.0 : -1.0, corner & 4 ? 1.0 : -1.0);
  }
  points.emplace_back(0, 0, 0);
  const KdTree tree(points);
  const Neighbors all = tree.knn(Vec3::Zero(), 9);
  ASSERT_EQ(all.size(), 9u);
  EXPECT_EQ(all.indices.front(), 8u);
  EXPECT_EQ(all.squared_distances_m2.front(), 0.0);
  for (std::size_t j = 1; j < 9; ++j) {
    EXPECT_EQ(all.indices[j], j - 1);
    EXPECT_EQ(all.squared_distances_m2[j], 3.0);
  }
  Neighbors buffer;
  tree.knn(Vec3::Zero(), 9, buffer);
  EXPECT_EQ(buffer.indices, all.indices);
}

TEST(KdTree, KZeroFindsNothing) {
  const KdTree tree({Vec3::Zero(), Vec3::Ones()});
  EXPECT_TRUE(tree.knn(Vec3::Zero(), 0).empty());
}

TEST(KdTree, RejectsNonFiniteInputAndQueries) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(KdTree({Vec3::Zero(), Vec3(nan, 0, 0)}), Error);
  EXPECT_THROW(KdTree({Vec3(0, std::numeric_limits<double>::infinity(), 0)}), Error);
  const KdTree tree({Vec3::Zero()});
  EXPECT_THROW(tree.knn(Vec3(nan, 0, 0), 1), Error);
  EXPECT_THROW(tree.radius(Vec3::Zero(), -1.0), Error);
  EXPECT_THROW(tree.radius(Vec3::Zero(), nan), Error);
  Neighbors nb;
  EXPECT_THROW(tree.knn(Vec3(nan, 0, 0), 1, nb), Error);
  std::vector<std::size_t> indices;
  EXPECT_THROW(tree.radius_indices(Vec3::Zero(), -1.0, indices), Error);
  EXPECT_THROW(tree.radius_indices(Vec3::Zero(), nan, indices), Error);
  EXPECT_THROW(tree.radius_indices(Vec3(0, nan, 0), 1.0, indices), Error);
  Neighbor one;
  EXPECT_THROW(tree.nearest_within(Vec3::Zero(), -1.0, one), Error);
  EXPECT_THROW(tree.nearest_within(Vec3::Zero(), nan, one), Error);
  EXPECT_THROW(tree.nearest_within(Vec3(nan, 0, 0), 1.0, one), Error);
}

TEST(KdTree, OwnsItsPointsAndSurvivesMoves) {
  std::vector<Vec3> points = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}};
  KdTree tree(points);
  points.clear();  // the tree kept its own copy
  KdTree moved(std::move(tree));
  EXPECT_EQ(moved.nearest(Vec3(0.9, 0, 0)).index, 1u);
  KdTree assigned({Vec3(5, 5, 5)});
  assigned = std::move(moved);
  EXPECT_EQ(assigned.nearest(Vec3(0, 1.9, 0)).index, 2u);
  EXPECT_EQ(assigned.size(), 3u);
}

// Row i of knn_lists is the k nearest other points of point i: brute force's first k after
// dropping i, up to which of the ties at the k-th distance.
void expect_rows_match_brute_force(const std::vector<Vec3>& points, const NeighborLists& lists,
                                   std::size_t k) {
  ASSERT_EQ(lists.size(), points.size());
  EXPECT_EQ(lists.k, k);
  for (std::size_t i = 0; i < points.size(); ++i) {
    auto truth = brute_force(points, points[i]);
    truth.erase(std::find_if(truth.begin(), truth.end(),
                             [&](const auto& entry) { return entry.second == i; }));
    const std::size_t expected = std::min(k, truth.size());
    ASSERT_EQ(lists.row_end(i) - lists.row_begin(i), expected) << i;
    std::vector<std::size_t> row;
    for (std::size_t j = 0; j < expected; ++j) {
      const std::size_t at = lists.row_begin(i) + j;
      EXPECT_NE(lists.indices[at], i);
      EXPECT_TRUE(same_distance(lists.squared_distances_m2[at], truth[j].first)) << i << " " << j;
      EXPECT_TRUE(same_distance(lists.squared_distances_m2[at],
                                squared_distance(points[lists.indices[at]], points[i])));
      row.push_back(lists.indices[at]);
    }
    std::sort(row.begin(), row.end());
    EXPECT_EQ(std::adjacent_find(row.begin(), row.end()), row.end()) << "repeated in row " << i;
  }
}

// Both ways of building the lists: over a tree, and over the grid of the points alone.
void expect_lists_match_brute_force(const std::vector<Vec3>& points, std::size_t k) {
  expect_rows_match_brute_force(points, knn_lists(KdTree(points), k), k);
  expect_rows_match_brute_force(points, knn_lists(points, k), k);
}

TEST(NeighborLists, MatchBruteForceOnACubeAndWithDuplicates) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  std::vector<Vec3> points;
  for (int i = 0; i < 600; ++i) points.emplace_back(u(rng), u(rng), u(rng));
  expect_lists_match_brute_force(points, 20);
  // Every position four times: each point's three twins come first, at distance 0.
  std::vector<Vec3> twins;
  for (int rep = 0; rep < 4; ++rep) twins.insert(twins.end(), points.begin(), points.begin() + 50);
  expect_lists_match_brute_force(twins, 6);
  // Fewer points than k: every other point.
  expect_lists_match_brute_force({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 2, 0)}, 20);
  EXPECT_EQ(knn_lists(KdTree({}), 5).size(), 0U);
  EXPECT_EQ(knn_lists(std::vector<Vec3>{}, 5).size(), 0U);
  EXPECT_EQ(knn_lists(points, 0).indices.size(), 0U);
}

// The layouts that exercise the grid's paths: a surface (the scans it is for, most points
// proven by their cell's block), a dense patch with strays far off (the wider block and the
// tree), a crowd of coincident points (one bucket holding everything), a line, a far outlier
// that makes the grid too fine (the tree for all), and coordinates a kilometre from the origin.
TEST(NeighborLists, GridMatchesBruteForceOnSurfacesStraysAndDegenerateSets) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 2e-4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> shell;  // a 20 mm sphere's upper half seen through 0.2 mm depth noise
  for (int i = 0; i < 2000; ++i) {
    const double z = u(rng), phi = 2 * std::numbers::pi * u(rng), r = std::sqrt(1 - z * z);
    shell.emplace_back(0.02 * r * std::cos(phi), 0.02 * r * std::sin(phi), 0.02 * z + noise(rng));
  }
  expect_lists_match_brute_force(shell, 20);

  std::vector<Vec3> strays = shell;
  for (int i = 0; i < 40; ++i) strays.emplace_back(0.2 * u(rng), 0.2 * u(rng), 0.1 + 0.1 * u(rng));
  expect_lists_match_brute_force(strays, 20);

  std::vector<Vec3> crowd(300, Vec3(0.01, 0.02, 0.03));
  for (int i = 0; i < 300; ++i) crowd.emplace_back(0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng));
  expect_lists_match_brute_force(crowd, 12);

  std::vector<Vec3> line;
  for (int i = 0; i < 400; ++i) line.emplace_back(1e-3 * i, 0.0, 0.0);
  expect_lists_match_brute_force(line, 8);

  std::vector<Vec3> far_outlier = shell;
  far_outlier.emplace_back(5e3, 0.0, 0.0);
  expect_lists_match_brute_force(far_outlier, 20);

  std::vector<Vec3> offset;
  for (const Vec3& p : shell) offset.push_back(p + Vec3(1e3, -1e3, 5e2));
  expect_lists_match_brute_force(offset, 20);

  std::vector<Vec3> bad = shell;
  bad[7].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(knn_lists(bad, 20), Error);
}

TEST(NeighborLists, RestrictKeepsTheSubsetsOwnNeighboursRenumbered) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  std::vector<Vec3> points;
  for (int i = 0; i < 300; ++i) points.emplace_back(u(rng), u(rng), u(rng));
  const NeighborLists lists = knn_lists(KdTree(points), 12);
  std::vector<std::size_t> subset;
  for (std::size_t i = 0; i < points.size(); i += 3) subset.push_back(i);
  const NeighborLists sub = restrict_lists(lists, subset);
  ASSERT_EQ(sub.size(), subset.size());
  for (std::size_t s = 0; s < subset.size(); ++s) {
    // The subset's members among the original row, in the same order, renumbered.
    std::vector<std::size_t> expected;
    for (std::size_t j = lists.row_begin(subset[s]); j < lists.row_end(subset[s]); ++j) {
      if (lists.indices[j] % 3 == 0) expected.push_back(lists.indices[j] / 3);
    }
    const std::vector<std::size_t> got(
        sub.indices.begin() + static_cast<std::ptrdiff_t>(sub.row_begin(s)),
        sub.indices.begin() + static_cast<std::ptrdiff_t>(sub.row_end(s)));
    EXPECT_EQ(got, expected) << s;
  }
  EXPECT_THROW(restrict_lists(lists, {0, 0}), Error);
  EXPECT_THROW(restrict_lists(lists, {points.size()}), Error);
}

}  // namespace
}  // namespace fruitmesh
