#pragma once
/// \file
/// Thinning a point set to one point per cube of a uniform grid (cells indexed from the
/// origin). The kept points are input points, so indices into the input stay meaningful.

#include <cstddef>
#include <vector>

#include "fruitmesh/core/types.hpp"

namespace fruitmesh {

/// Which point of a cell stands for it.
enum class VoxelPick {
  kCentral,   ///< the one nearest the cell's points' mean: an even, unbiased sample
  kOutermost  ///< the one farthest from the mean of all the points: a hull's likely vertex
};

/// Indices (increasing) of one point per occupied cell of edge `cell_m`. Throws Error for a
/// cell that is not finite and positive, or a non-finite coordinate.
std::vector<std::size_t> voxel_thin(const std::vector<Vec3>& points, double cell_m, VoxelPick pick);

}  // namespace fruitmesh
