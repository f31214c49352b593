#pragma once
/// \file
/// Ray casting with Embree: the volume as an integral of inside lengths along a grid of
/// parallel rays, and an inside/outside test that tolerates small holes.

#include <cstddef>
#include <memory>

#include "fruitmesh/core/mesh.hpp"

namespace fruitmesh {

struct RayVolumeParams {
  /// Rays across the longer side of the mesh's xy bounding box (cells nearly square). 1024
  /// keeps the grid error at or below 4e-5 relative on the reference and YCB meshes
  /// (docs/audit.md, with its cost and the errors at 256 and 2048), well inside the 1e-3 the
  /// audit promises.
  int resolution = 1024;
  int threads = 1;  ///< ray loop and BVH build; 1 since batch runs parallelise across samples
};

struct RayVolumeResult {
  double volume_m3 = 0;      ///< sum over rays of inside length times cell area
  double cell_area_m2 = 0;   ///< area each ray stands for
  std::size_t rays = 0;      ///< rays cast, one per grid cell
  std::size_t rays_hit = 0;  ///< rays that met the surface
  std::size_t odd_rays = 0;  ///< rays whose hit count stayed odd even when shifted (holes,
                             ///< non-manifold seams); they add nothing to the volume
};

struct InsideParams {
  /// Directions the parity is taken along; the point is inside when most say so. 7 lets a
  /// hole spoil up to 3 directions, and an odd count makes ties impossible.
  int directions = 7;
};

struct InsideResult {
  bool inside = false;
  int votes_inside = 0;  ///< directions whose crossing count was odd
  int directions = 0;    ///< directions cast
};

/// An Embree scene of one mesh (the BVH is the expensive part): build once, then ask for the
/// volume and any number of inside tests. Vertices are stored as floats relative to the
/// bounding-box centre; hit depths are recomputed in double from the triangle's plane.
class RayCaster {
 public:
  /// Error for a mesh with no faces, a face index out of range, or non-finite vertices.
  explicit RayCaster(const Mesh& mesh, int threads = 1);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  /// Rays along +z through the centres of a grid that tiles the xy bounding box exactly
  /// (resolution cells across the longer side, as many across the other as keep the cells
  /// nearly square); on each ray
  /// the hits are sorted and paired (entry, exit), coincident hits of one edge or vertex
  /// counted once. A ray with an odd count is re-cast at a shifted origin (up to 3 times)
  /// before it is given up as odd. Error for resolution < 1 or threads < 1.
  RayVolumeResult volume(const RayVolumeParams& params = {}) const;

  /// Crossing-parity vote over params.directions fixed, well spread directions.
  InsideResult inside(const Vec3& point, const InsideParams& params = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// RayCaster(mesh, params.threads).volume(params).
RayVolumeResult ray_volume(const Mesh& mesh, const RayVolumeParams& params = {});

/// RayCaster(mesh).inside(point, params).inside.
bool point_inside(const Mesh& mesh, const Vec3& point, const InsideParams& params = {});

}  // namespace fruitmesh
