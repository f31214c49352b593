#include "embree_scene.hpp"

#include <cmath>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh::rig::detail {

RayScene::RayScene(std::shared_ptr<const EmbreeDevice> device) : device_(std::move(device)) {
  scene_ = fruitmesh::detail::new_robust_scene(device_->get());
}

RayScene::~RayScene() { rtcReleaseScene(scene_); }

unsigned RayScene::add_mesh(std::vector<Vec3> vertices, std::vector<Triangle> faces) {
  for (const Triangle& f : faces) {
    for (const std::uint32_t index : f) {
      if (index >= vertices.size()) throw Error("rig: face refers to a missing vertex");
    }
  }
  RTCGeometry geometry =
      fruitmesh::detail::new_triangle_geometry(device_->get(), vertices, faces, "rig");
  for (const Vec3& p : vertices) bounds_.extend(p);
  rtcCommitGeometry(geometry);
  const unsigned id = rtcAttachGeometry(scene_, geometry);
  rtcReleaseGeometry(geometry);
  meshes_.push_back({std::move(vertices), std::move(faces)});
  return id;
}

void RayScene::commit() { rtcCommitScene(scene_); }

RayHit RayScene::intersect(const Vec3& origin, const Vec3& direction, double t_near,
                           double t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit ray = fruitmesh::detail::embree_ray(origin, direction, t_near, t_far);
  rtcIntersect1(scene_, &context, &ray);
  RayHit hit;
  if (ray.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.mesh = ray.hit.geomID;
  hit.triangle = ray.hit.primID;
  hit.u = ray.hit.u;
  hit.v = ray.hit.v;
  hit.t = ray.ray.tfar;
  hit.t = refine(hit, origin, direction);
  return hit;
}

double RayScene::refine(const RayHit& hit, const Vec3& origin, const Vec3& direction) const {
  const StoredMesh& mesh = meshes_[hit.mesh];
  const Triangle& tri = mesh.faces[hit.triangle];
  const Vec3& a = mesh.vertices[tri[0]];
  const Vec3 normal = (mesh.vertices[tri[1]] - a).cross(mesh.vertices[tri[2]] - a);
  const double t = fruitmesh::detail::ray_plane_depth(a, normal, origin, direction);
  // Keep Embree's t when the ray lies in the plane (t not finite) or meets it so obliquely that
  // the refinement is no better.
  return std::isfinite(t) && std::abs(t - hit.t) <= 1e-6 * (1.0 + std::abs(hit.t)) ? t : hit.t;
}

void RayScene::intersect_coherent(const Vec3& origin, const Vec3* directions, std::size_t count,
                                  RayHit* hits) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  std::vector<RTCRayHit> rays(count);
  for (std::size_t i = 0; i < count; ++i) {
    rays[i] = fruitmesh::detail::embree_ray(origin, directions[i]);
  }
  rtcIntersect1M(scene_, &context, rays.data(), static_cast<unsigned>(count), sizeof(RTCRayHit));
  for (std::size_t i = 0; i < count; ++i) {
    RayHit& hit = hits[i];
    hit = RayHit{};
    if (rays[i].hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
    hit.mesh = rays[i].hit.geomID;
    hit.triangle = rays[i].hit.primID;
    hit.u = rays[i].hit.u;
    hit.v = rays[i].hit.v;
    hit.t = rays[i].ray.tfar;
    hit.t = refine(hit, origin, directions[i]);
  }
}

bool RayScene::occluded(const Vec3& origin, const Vec3& direction, double t_near,
                        double t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray = fruitmesh::detail::embree_ray(origin, direction, t_near, t_far).ray;
  rtcOccluded1(scene_, &context, &ray);
  return ray.tfar < 0.0f;  // Embree sets tfar to -inf on a hit
}

}  // namespace fruitmesh::rig::detail
