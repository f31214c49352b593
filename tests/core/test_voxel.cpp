#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "fruitmesh/core/cell_key.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/voxel.hpp"

namespace fruitmesh {
namespace {

std::tuple<long, long, long> cell_of(const Vec3& p, double cell) {
  return {static_cast<long>(std::floor(p.x() / cell)), static_cast<long>(std::floor(p.y() / cell)),
          static_cast<long>(std::floor(p.z() / cell))};
}

std::vector<Vec3> random_points(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.02, 0.02);
  std::vector<Vec3> points;
  for (int i = 0; i < n; ++i) points.emplace_back(u(rng), u(rng), u(rng));
  return points;
}

TEST(VoxelThin, OnePointPerOccupiedCellChosenByTheRule) {
  const std::vector<Vec3> points = random_points(3000, 1);
  constexpr double kCell = 0.005;
  std::set<std::tuple<long, long, long>> occupied;
  for (const Vec3& p : points) occupied.insert(cell_of(p, kCell));
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : points) mean += p;
  mean /= static_cast<double>(points.size());

  for (VoxelPick pick : {VoxelPick::kCentral, VoxelPick::kOutermost}) {
    const std::vector<std::size_t> kept = voxel_thin(points, kCell, pick);
    ASSERT_EQ(kept.size(), occupied.size());
    std::set<std::tuple<long, long, long>> seen;
    for (std::size_t j = 0; j < kept.size(); ++j) {
      if (j > 0) {
        EXPECT_LT(kept[j - 1], kept[j]);  // increasing
      }
      const auto cell = cell_of(points[kept[j]], kCell);
      EXPECT_TRUE(seen.insert(cell).second);
      // Brute force over the cell's points: no other beats the kept one by the rule.
      Vec3 cell_mean = Vec3::Zero();
      int count = 0;
      for (const Vec3& p : points) {
        if (cell_of(p, kCell) == cell) {
          cell_mean += p;
          ++count;
        }
      }
      cell_mean /= count;
      for (const Vec3& p : points) {
        if (cell_of(p, kCell) != cell) continue;
        if (pick == VoxelPick::kCentral) {
          EXPECT_LE((points[kept[j]] - cell_mean).squaredNorm(), (p - cell_mean).squaredNorm());
        } else {
          EXPECT_GE((points[kept[j]] - mean).squaredNorm(), (p - mean).squaredNorm());
        }
      }
    }
  }
}

TEST(VoxelThin, CellsFinerThanTheSpacingKeepEveryPoint) {
  const std::vector<Vec3> points = random_points(500, 2);
  EXPECT_EQ(voxel_thin(points, 1e-9, VoxelPick::kCentral).size(), points.size());
  EXPECT_TRUE(voxel_thin({}, 0.001, VoxelPick::kCentral).empty());
}

TEST(CellKey, PacksThreeIndicesInKeyOrder) {
  const std::uint64_t last = kCellKeyAxisMask;
  for (const auto& [x, y, z] :
       {std::array<std::uint64_t, 3>{0, 0, 0}, {1, 2, 3}, {last, 0, last}, {last, last, last}}) {
    const auto cell = unpack_cell_key(pack_cell_key(x, y, z));
    EXPECT_EQ(cell[0], static_cast<std::int64_t>(x));
    EXPECT_EQ(cell[1], static_cast<std::int64_t>(y));
    EXPECT_EQ(cell[2], static_cast<std::int64_t>(z));
  }
  // x is the most significant: a step in x outweighs any y and z.
  EXPECT_LT(pack_cell_key(0, last, last), pack_cell_key(1, 0, 0));
  EXPECT_LT(pack_cell_key(4, 0, last), pack_cell_key(4, 1, 0));
}

TEST(CellKey, OriginCellsAreDistinctAndWrapFarAway) {
  constexpr double kCell = 0.001;
  // Either side of the origin and of a cell boundary: distinct cells, distinct keys.
  EXPECT_NE(origin_cell_key(Vec3(-0.0001, 0, 0), kCell),
            origin_cell_key(Vec3(0.0001, 0, 0), kCell));
  EXPECT_EQ(origin_cell_key(Vec3(0.0011, 0.0019, -0.0001), kCell),
            origin_cell_key(Vec3(0.0019, 0.0011, -0.0009), kCell));
  // 2^21 cells apart along an axis is the same key (the documented merge).
  const double wrap = kCell * static_cast<double>(kCellKeyAxisMask + 1);
  EXPECT_EQ(origin_cell_key(Vec3(0.0005, 0, 0), kCell),
            origin_cell_key(Vec3(0.0005 + wrap, 0, 0), kCell));
  // Coordinates no index can hold land in cell 0 instead of undefined behaviour.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(origin_cell_key(Vec3(nan, 1e300, -1e300), kCell), pack_cell_key(0, 0, 0));
}

TEST(VoxelThin, RejectsBadCellsAndCoordinates) {
  const std::vector<Vec3> points = random_points(10, 3);
  EXPECT_THROW(voxel_thin(points, 0.0, VoxelPick::kCentral), Error);
  EXPECT_THROW(voxel_thin(points, std::numeric_limits<double>::infinity(), VoxelPick::kCentral),
               Error);
  std::vector<Vec3> bad = points;
  bad[4].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(voxel_thin(bad, 0.001, VoxelPick::kOutermost), Error);
}

}  // namespace
}  // namespace fruitmesh
