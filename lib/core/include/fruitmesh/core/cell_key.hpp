#pragma once
/// \file
/// Cells of a uniform grid named by one 64-bit key, 21 bits per axis with x the most
/// significant, so that keys sort as the cells do by x, then y, then z (the grids that walk a
/// run of consecutive z cells rely on it). One packing for every grid of the library.

#include <array>
#include <cmath>
#include <cstdint>

#include "fruitmesh/core/types.hpp"

namespace fruitmesh {

inline constexpr int kCellKeyBits = 21;
inline constexpr std::uint64_t kCellKeyAxisMask = (std::uint64_t{1} << kCellKeyBits) - 1;

/// The key of cell (x, y, z), each index in [0, 2^21).
constexpr std::uint64_t pack_cell_key(std::uint64_t x, std::uint64_t y, std::uint64_t z) {
  return x << (2 * kCellKeyBits) | y << kCellKeyBits | z;
}

/// The cell indices of a key, x first.
constexpr std::array<std::int64_t, 3> unpack_cell_key(std::uint64_t key) {
  return {static_cast<std::int64_t>(key >> (2 * kCellKeyBits)),
          static_cast<std::int64_t>((key >> kCellKeyBits) & kCellKeyAxisMask),
          static_cast<std::int64_t>(key & kCellKeyAxisMask)};
}

/// The key of the cell of edge `cell_m` that holds p, on the grid whose cell 0 starts at the
/// origin. Each index is taken modulo 2^21 (two million cells, two kilometres at 1 mm), so
/// cells that far apart share a key and are merged: a grid over them keeps fewer cells, never
/// invents one. A coordinate that is not finite, or whose index a 64-bit integer cannot hold,
/// is in cell 0.
inline std::uint64_t origin_cell_key(const Vec3& p, double cell_m) {
  constexpr double kInt64Limit = 9.2e18;
  const auto axis = [&](double x) {
    const double index = std::floor(x / cell_m);
    const std::int64_t cell = std::abs(index) < kInt64Limit ? static_cast<std::int64_t>(index) : 0;
    return static_cast<std::uint64_t>(cell) & kCellKeyAxisMask;
  };
  return pack_cell_key(axis(p.x()), axis(p.y()), axis(p.z()));
}

}  // namespace fruitmesh
