#pragma once
// The rig's scene of triangle meshes, queried with single rays and coherent streams, over the
// Embree bridge (fruitmesh/detail/embree.hpp). Embree works in float; every hit is refined here
// in double against the hit triangle's plane, so a hit point lies on its triangle to double
// rounding, not float's.

#include <embree3/rtcore.h>

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "fruitmesh/core/mesh.hpp"
#include "fruitmesh/detail/embree.hpp"

namespace fruitmesh::rig::detail {

using fruitmesh::detail::EmbreeDevice;

/// A ray hit: which mesh and triangle, where along the ray, and Embree's barycentrics.
struct RayHit {
  static constexpr unsigned kNone = RTC_INVALID_GEOMETRY_ID;
  unsigned mesh = kNone;  ///< index of the mesh in the scene, kNone for a miss
  unsigned triangle = 0;
  double t = std::numeric_limits<double>::infinity();  ///< origin + t * direction is the hit
  double u = 0, v = 0;  ///< weights of the triangle's second and third corner
  bool hit() const { return mesh != kNone; }
};

/// Triangle meshes in one frame, built once and then queried (queries are thread-safe).
class RayScene {
 public:
  explicit RayScene(std::shared_ptr<const EmbreeDevice> device);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  /// Adds a mesh given in the scene's frame; returns its index (0, 1, ...). Call before commit.
  unsigned add_mesh(std::vector<Vec3> vertices, std::vector<Triangle> faces);
  /// Builds the BVH. Robust mode: Embree's watertight variant of the triangle test, so rays
  /// through a shared edge do not slip between its two triangles.
  void commit();

  /// First hit of origin + t * direction for t in (t_near, t_far).
  RayHit intersect(const Vec3& origin, const Vec3& direction, double t_near = 0.0,
                   double t_far = std::numeric_limits<double>::infinity()) const;
  /// First hits of `count` rays from one origin (t in (0, inf)), traced together as a coherent
  /// stream: Embree packs neighbouring rays, several times faster than one by one for camera
  /// rays. hits[i] belongs to directions[i].
  void intersect_coherent(const Vec3& origin, const Vec3* directions, std::size_t count,
                          RayHit* hits) const;
  /// Whether anything lies on origin + t * direction for t in [t_near, t_far].
  bool occluded(const Vec3& origin, const Vec3& direction, double t_near, double t_far) const;

  const std::vector<Vec3>& vertices(unsigned mesh) const { return meshes_[mesh].vertices; }
  const std::vector<Triangle>& faces(unsigned mesh) const { return meshes_[mesh].faces; }
  /// Axis-aligned bounds of everything added; empty() when nothing was.
  const Eigen::AlignedBox3d& bounds() const { return bounds_; }

 private:
  /// t refined in double against the plane of the hit triangle.
  double refine(const RayHit& hit, const Vec3& origin, const Vec3& direction) const;

  struct StoredMesh {
    std::vector<Vec3> vertices;
    std::vector<Triangle> faces;
  };
  std::shared_ptr<const EmbreeDevice> device_;
  RTCScene scene_ = nullptr;
  std::vector<StoredMesh> meshes_;
  Eigen::AlignedBox3d bounds_;
};

}  // namespace fruitmesh::rig::detail
