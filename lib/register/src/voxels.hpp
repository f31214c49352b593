#pragma once
// Voxel averages of point sets, for the template's feature and pair samples and the scene's
// (internal to the register module).

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "fruitmesh/core/cell_key.hpp"
#include "fruitmesh/core/types.hpp"

namespace fruitmesh::detail {

/// Points (and normals, when given) averaged per voxel, in order of first appearance.
struct Voxelized {
  std::vector<Vec3> points;
  std::vector<Vec3> normals;
};

inline Voxelized voxelize(const std::vector<Vec3>& points, const std::vector<Vec3>* normals,
                          double voxel) {
  std::unordered_map<std::uint64_t, std::size_t> slot;
  slot.reserve(points.size());
  Voxelized out;
  std::vector<double> count;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto [it, fresh] = slot.try_emplace(origin_cell_key(points[i], voxel), out.points.size());
    if (fresh) {
      out.points.push_back(Vec3::Zero());
      if (normals) out.normals.push_back(Vec3::Zero());
      count.push_back(0.0);
    }
    out.points[it->second] += points[i];
    if (normals) out.normals[it->second] += (*normals)[i];
    count[it->second] += 1.0;
  }
  for (std::size_t v = 0; v < out.points.size(); ++v) {
    out.points[v] /= count[v];
    if (normals && out.normals[v].norm() > 0.0) out.normals[v].normalize();
  }
  return out;
}

/// How many voxels the points occupy.
inline std::size_t occupied_voxels(const std::vector<Vec3>& points, double voxel) {
  std::unordered_set<std::uint64_t> keys;
  keys.reserve(points.size());
  for (const Vec3& p : points) keys.insert(origin_cell_key(p, voxel));
  return keys.size();
}

}  // namespace fruitmesh::detail
