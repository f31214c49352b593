#pragma once
// What the rig's renderer and the volume module's ray caster both need from Embree's C API,
// written once: a device, a robust scene, triangle geometry from the library's mesh type, and
// rays. Each keeps its own queries (first hits, streams, every crossing). Embree works in float;
// the callers refine hits in double against the hit triangle's plane (ray_plane_depth).
// Header-only and private to the modules that use Embree (target fruitmesh::embree_bridge):
// Embree stays out of every public header.

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh.hpp"

namespace fruitmesh::detail {

/// An Embree device with a fixed number of build threads ("threads=N" in its configuration).
/// `who` begins its error messages ("rig", "ray casting").
class EmbreeDevice {
 public:
  explicit EmbreeDevice(int threads, const std::string& who) {
    if (threads < 1) throw Error(who + ": thread count must be at least 1");
    const std::string config = "threads=" + std::to_string(threads);
    device_ = rtcNewDevice(config.c_str());
    if (device_ == nullptr) throw Error(who + ": cannot create an Embree device");
  }
  ~EmbreeDevice() { rtcReleaseDevice(device_); }
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;
  RTCDevice get() const { return device_; }

 private:
  RTCDevice device_ = nullptr;
};

/// A scene for triangle meshes, robust (Embree's watertight triangle test, so rays through a
/// shared edge do not slip between its two triangles) and of medium build quality.
inline RTCScene new_robust_scene(RTCDevice device) {
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
  return scene;
}

/// A triangle geometry holding `vertices` (rounded to float) and `faces`, not yet committed;
/// the caller owns it. Error, beginning with `who`, when Embree cannot allocate its buffers.
inline RTCGeometry new_triangle_geometry(RTCDevice device, const std::vector<Vec3>& vertices,
                                         const std::vector<Triangle>& faces,
                                         const std::string& who) {
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertices.size()));
  auto* f = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), faces.size()));
  if (v == nullptr || f == nullptr) {
    rtcReleaseGeometry(geometry);
    throw Error(who + ": Embree cannot allocate a mesh of " + std::to_string(faces.size()) +
                " triangles");
  }
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(vertices[i][k]);
  }
  for (std::size_t i = 0; i < faces.size(); ++i) {
    for (int k = 0; k < 3; ++k) f[3 * i + k] = faces[i][k];
  }
  return geometry;
}

/// The float ray origin + t direction, t in [t_near, t_far], every mask bit set, no hit yet.
inline RTCRayHit embree_ray(const Vec3& origin, const Vec3& direction, double t_near = 0.0,
                            double t_far = std::numeric_limits<double>::infinity()) {
  RTCRayHit ray{};
  ray.ray.org_x = static_cast<float>(origin.x());
  ray.ray.org_y = static_cast<float>(origin.y());
  ray.ray.org_z = static_cast<float>(origin.z());
  ray.ray.dir_x = static_cast<float>(direction.x());
  ray.ray.dir_y = static_cast<float>(direction.y());
  ray.ray.dir_z = static_cast<float>(direction.z());
  ray.ray.tnear = static_cast<float>(t_near);
  ray.ray.tfar =
      std::isfinite(t_far) ? static_cast<float>(t_far) : std::numeric_limits<float>::infinity();
  ray.ray.mask = 0xffffffffu;
  ray.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  return ray;
}

/// Where origin + t direction meets the plane of triangle (a, b, c), in double: the hit's depth
/// to double rounding where Embree's is float's. `normal` is (b - a) x (c - a), unnormalised;
/// the ratio is infinite or NaN for a ray in the plane, which each caller treats its own way.
inline double ray_plane_depth(const Vec3& a, const Vec3& normal, const Vec3& origin,
                              const Vec3& direction) {
  return normal.dot(a - origin) / normal.dot(direction);
}

}  // namespace fruitmesh::detail
