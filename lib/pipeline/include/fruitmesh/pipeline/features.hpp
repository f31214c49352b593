#pragma once
/// \file
/// What the weight models see of one fruit: the hull volume, the depth, the box of the
/// observed (uncompleted) cloud, and the shape descriptors of the random-forest comparison.

#include <array>
#include <vector>

#include "fruitmesh/core/point_cloud.hpp"

namespace fruitmesh {

/// Number of bins of the height histogram in the random-forest features.
inline constexpr int kHeightHistogramBins = 8;

/// Features of one fruit view. Lengths in metres, volume in cm^3.
struct FruitFeatures {
  double volume_cm3 = 0;  ///< V of eqs. 11-12: the completed hull's volume
  double depth_m = 0;     ///< D of eq. 12: camera z of the fruit-cloud centroid
  double aabb_x_m = 0;    ///< extents of the observed cloud's AABB in the fruit frame
  double aabb_y_m = 0;
  double aabb_z_m = 0;
  double height_m = 0;        ///< z_plane - z_min: from the top of the fruit to the plane
  std::vector<double> shape;  ///< shape descriptors (shape_descriptors()), for `rf`
};

/// The random-forest inputs of ref. [23] that a partial cloud gives, from the fruit cloud in
/// the fruit frame and the plane height z_plane_m: projected area on the plane (cm^2, the
/// convex hull of the xy projection), the AABB extents (m), the square roots of the PCA
/// eigenvalues (m), the fraction of points in each of kHeightHistogramBins equal bins of
/// height above the plane (0 to the top), and the depth D (m). 16 numbers.
std::vector<double> shape_descriptors(const PointCloud& fruit_frame_cloud, double z_plane_m,
                                      double depth_m);

/// Names of the shape descriptors, in order (for model files and docs).
std::vector<const char*> shape_descriptor_names();

}  // namespace fruitmesh
