#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <tuple>
#include <vector>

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
