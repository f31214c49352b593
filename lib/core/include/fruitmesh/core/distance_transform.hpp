#pragma once
/// \file
/// Distance to the nearest marked cell of a grid, by the two-pass chamfer transform with
/// weights 1 and sqrt(2) (Borgefors, "Distance transformations in digital images", 1986): at
/// most 8% above the Euclidean distance, in one forward and one backward sweep.

#include <cstdint>
#include <vector>

namespace fruitmesh {

/// For every cell of a row-major `width` x `height` grid, its chamfer distance in cells to the
/// nearest cell with `marked` non-zero; cells of a grid with no marked cell get `far`. Error
/// when `marked` is not width * height long or a size is negative.
std::vector<double> chamfer_distance(const std::vector<std::uint8_t>& marked, int width, int height,
                                     double far = 1e9);

}  // namespace fruitmesh
