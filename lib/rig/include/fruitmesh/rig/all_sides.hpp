#pragma once
/// \file
/// Clouds of fruit seen from all sides, as a turntable, a ring of cameras or photogrammetry
/// fuses them: points spread evenly over the whole closed surface with Gaussian noise, in the
/// frame of one camera looking at the fruit. The rig's truth for the estimate chain's
/// all-sides path (docs/rig.md, "Seen from all sides").

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "fruitmesh/core/mesh.hpp"
#include "fruitmesh/core/point_cloud.hpp"
#include "fruitmesh/rig/dataset.hpp"

namespace fruitmesh::rig {

struct AllSidesParams {
  std::size_t points = 30000;  ///< per cloud
  double sigma_m = 0.0005;     ///< [m] Gaussian noise per axis, isotropic
  double distance_m = 0.4;     ///< [m] the fruit's centroid on the camera's optical axis
  std::uint64_t seed = 1;      ///< per fruit, seed + its index
};

/// `count` points on the closed mesh's surface, uniform by area (a face drawn in proportion to
/// its area, a point uniform on it), each moved by isotropic Gaussian noise of `sigma_m` per
/// axis, in the mesh's frame. Error for a mesh without area, count 0, or a negative sigma.
PointCloud sample_all_sides(const Mesh& mesh, std::size_t count, double sigma_m,
                            std::uint64_t seed);

/// One cloud a fruit, clouds/<fruit_id>_all.ply, the fruit turned by a uniform random
/// rotation (seeded) and its centroid at distance_m along the camera's z axis;
/// meshes/<fruit_id>.ply, manifest.csv (the dataset's columns: height_m the distance, roll_deg 0)
/// and poses.json (noise model "gauss", tilt 0). Checks everything before writing anything, as
/// write_scan does.
ScanResult write_all_sides(const std::vector<DatasetFruit>& fruits,
                           const std::filesystem::path& out, const AllSidesParams& params = {});

}  // namespace fruitmesh::rig
