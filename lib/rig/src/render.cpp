#include "fruitmesh/rig/render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <thread>

#include "embree_scene.hpp"
#include "fruitmesh/core/error.hpp"

namespace fruitmesh::rig {
namespace {

/// An object as the renderer keeps it: world geometry lives in the RayScene; the smooth
/// normals and the appearance are kept here for shading.
struct PreparedObject {
  std::shared_ptr<const FruitModel> model;
  std::shared_ptr<const Appearance> look;  ///< the model's own, or one set_appearance gave
  std::vector<Vec3> vertex_normals;        ///< world frame, area-weighted, unit (zero if isolated)
};

std::vector<Vec3> area_weighted_normals(const std::vector<Vec3>& vertices,
                                        const std::vector<Triangle>& faces) {
  std::vector<Vec3> normals(vertices.size(), Vec3::Zero());
  for (const Triangle& f : faces) {
    // The cross product's length is twice the area: an area-weighted sum.
    const Vec3 n = (vertices[f[1]] - vertices[f[0]]).cross(vertices[f[2]] - vertices[f[0]]);
    for (const std::uint32_t i : f) normals[i] += n;
  }
  for (Vec3& n : normals) {
    const double length = n.norm();
    if (length > 0) n /= length;
  }
  return normals;
}

/// A colour channel from a real value: clamped to [0, 255], rounded half up.
std::uint8_t to_channel(double x) {
  return static_cast<std::uint8_t>(std::clamp(x, 0.0, 255.0) + 0.5);
}

Rgb8 blend(const Rgb8& a, const Rgb8& b, const Rgb8& c, double wa, double wb, double wc) {
  const auto mix = [&](std::uint8_t x, std::uint8_t y, std::uint8_t z) {
    return to_channel(wa * x + wb * y + wc * z);
  };
  return {mix(a.r, b.r, c.r), mix(a.g, b.g, c.g), mix(a.b, b.b, c.b)};
}

Rgb8 shade(const Rgb8& albedo, double light, const std::array<double, 3>& rgb) {
  return {to_channel(albedo.r * light * rgb[0]), to_channel(albedo.g * light * rgb[1]),
          to_channel(albedo.b * light * rgb[2])};
}

void check_light(const Light& light) {
  const auto fine = [](double x) { return x >= 0.0 && std::isfinite(x); };
  if (!fine(light.key) || !std::all_of(light.rgb.begin(), light.rgb.end(), fine)) {
    throw Error("rig: the light's key and colour must be non-negative numbers");
  }
}

void check_intrinsics(const Intrinsics& in) {
  if (in.width <= 0 || in.height <= 0 || !(in.fx > 0) || !(in.fy > 0) || !std::isfinite(in.cx) ||
      !std::isfinite(in.cy)) {
    throw Error("rig: camera intrinsics need a positive image size and focal lengths");
  }
}

}  // namespace

struct Renderer::Impl {
  std::shared_ptr<const detail::EmbreeDevice> device;
  detail::RayScene rays;
  std::vector<PreparedObject> objects;
  bool table = true;
  Rgb8 table_color;
  RenderParams params;

  Impl(const Scene& scene, const RenderParams& p)
      : device(std::make_shared<detail::EmbreeDevice>(p.threads, "rig")),
        rays(device),
        table(scene.table),
        table_color(scene.table_color),
        params(p) {
    if (!(p.ambient >= 0.0 && p.ambient <= 1.0)) throw Error("rig: ambient must be in [0, 1]");
    check_light(p.light);
    for (std::size_t k = 0; k < scene.objects.size(); ++k) {
      const SceneObject& object = scene.objects[k];
      const std::string which = "rig: scene object " + std::to_string(k);
      if (!object.model || object.model->mesh.empty()) throw Error(which + " has no mesh");
      if (!object.T_world_model.allFinite()) throw Error(which + " has a non-finite pose");
      const Mesh& mesh = object.model->mesh;
      try {
        check_appearance(mesh, object.model->appearance);
      } catch (const Error& e) {
        throw Error(which + ": " + e.what());
      }
      std::vector<Vec3> world(mesh.vertices.size());
      for (std::size_t i = 0; i < world.size(); ++i) {
        world[i] = transform_point(object.T_world_model, mesh.vertices[i]);
      }
      // The aliasing constructor: the appearance lives as long as the model it belongs to.
      objects.push_back({object.model,
                         std::shared_ptr<const Appearance>(object.model, &object.model->appearance),
                         area_weighted_normals(world, mesh.faces)});
      rays.add_mesh(std::move(world), mesh.faces);
    }
    rays.commit();
  }

  Rgb8 albedo_at(unsigned object, const detail::RayHit& hit) const {
    const Appearance& look = *objects[object].look;
    const double w0 = 1.0 - hit.u - hit.v;
    if (look.textured()) {
      const Triangle& t = look.uv_faces[hit.triangle];
      const Eigen::Vector2d uv = w0 * look.uv[t[0]] + hit.u * look.uv[t[1]] + hit.v * look.uv[t[2]];
      return look.texture.sample(uv.x(), uv.y());
    }
    if (!look.vertex_colors.empty()) {
      const Triangle& f = objects[object].model->mesh.faces[hit.triangle];
      return blend(look.vertex_colors[f[0]], look.vertex_colors[f[1]], look.vertex_colors[f[2]], w0,
                   hit.u, hit.v);
    }
    return look.albedo;
  }

  /// The image rectangle [u0, u1) x [v0, v1) outside which no ray can hit an object: the
  /// projection of the objects' bounding box, or the whole image when the box reaches behind
  /// the camera.
  std::array<int, 4> object_rectangle(const Camera& camera) const {
    const Intrinsics& in = camera.intrinsics;
    const Eigen::AlignedBox3d& box = rays.bounds();
    if (box.isEmpty()) return {0, 0, 0, 0};
    const Mat4 T_camera_world = rigid_inverse(camera.T_world_camera);
    double u_lo = INFINITY, u_hi = -INFINITY, v_lo = INFINITY, v_hi = -INFINITY;
    for (int corner = 0; corner < 8; ++corner) {
      const Vec3 p = transform_point(
          T_camera_world, box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)));
      if (!(p.z() > 1e-9)) return {0, in.width, 0, in.height};
      const double u = in.fx * p.x() / p.z() + in.cx, v = in.fy * p.y() / p.z() + in.cy;
      u_lo = std::min(u_lo, u);
      u_hi = std::max(u_hi, u);
      v_lo = std::min(v_lo, v);
      v_hi = std::max(v_hi, v);
    }
    // One pixel of slack on each side covers rounding in the projection.
    const auto clip = [](double x, int n) {
      return static_cast<int>(std::clamp(x, 0.0, static_cast<double>(n)));
    };
    return {clip(std::floor(u_lo) - 1, in.width), clip(std::ceil(u_hi) + 2, in.width),
            clip(std::floor(v_lo) - 1, in.height), clip(std::ceil(v_hi) + 2, in.height)};
  }

  void render_rows(const Camera& camera, const std::array<int, 4>& rect, int row_begin, int row_end,
                   RenderedView& view) const {
    const Intrinsics& in = camera.intrinsics;
    const Mat3 R = camera.T_world_camera.topLeftCorner<3, 3>();
    const Vec3 origin = camera.T_world_camera.topRightCorner<3, 1>();
    const double ambient = params.ambient;
    const double key = params.light.key;
    const std::array<double, 3>& tint = params.light.rgb;
    std::vector<Vec3> directions(static_cast<std::size_t>(in.width));
    std::vector<detail::RayHit> hits(directions.size());
    const bool rect_has_rows = rect[0] < rect[1];
    for (int v = row_begin; v < row_end; ++v) {
      for (int u = 0; u < in.width; ++u) {
        // Camera-frame direction with z = 1, so the hit's t is its camera z (its depth).
        directions[static_cast<std::size_t>(u)] =
            R * Vec3((u - in.cx) / in.fx, (v - in.cy) / in.fy, 1.0);
      }
      std::fill(hits.begin(), hits.end(), detail::RayHit{});
      if (rect_has_rows && v >= rect[2] && v < rect[3]) {
        rays.intersect_coherent(origin, directions.data() + rect[0],
                                static_cast<std::size_t>(rect[1] - rect[0]), hits.data() + rect[0]);
      }
      for (int u = 0; u < in.width; ++u) {
        const std::size_t pixel = static_cast<std::size_t>(v) * in.width + u;
        const Vec3& direction = directions[static_cast<std::size_t>(u)];
        const Vec3 unit = direction.normalized();
        const detail::RayHit& hit = hits[static_cast<std::size_t>(u)];
        const bool sees_table = table && origin.z() > 0.0 && direction.z() < 0.0;
        const double t_table = sees_table ? -origin.z() / direction.z() : INFINITY;
        if (hit.hit() && hit.t > 0.0 && hit.t <= t_table) {
          const std::vector<Vec3>& vertices = rays.vertices(hit.mesh);
          const Triangle& f = rays.faces(hit.mesh)[hit.triangle];
          const Vec3 normal =
              (vertices[f[1]] - vertices[f[0]]).cross(vertices[f[2]] - vertices[f[0]]).normalized();
          const std::vector<Vec3>& n = objects[hit.mesh].vertex_normals;
          const Vec3 smooth =
              ((1.0 - hit.u - hit.v) * n[f[0]] + hit.u * n[f[1]] + hit.v * n[f[2]]).normalized();
          view.depth_m[pixel] = hit.t;
          view.label[pixel] = static_cast<std::int32_t>(hit.mesh) + 1;
          view.cos_incidence[pixel] = static_cast<float>(std::abs(normal.dot(unit)));
          const double light = ambient + (1.0 - ambient) * key * std::abs(smooth.dot(unit));
          view.rgb[pixel] = shade(albedo_at(hit.mesh, hit), light, tint);
        } else if (sees_table) {
          const double cos_table = std::abs(unit.z());
          view.depth_m[pixel] = t_table;
          view.label[pixel] = kLabelTable;
          view.cos_incidence[pixel] = static_cast<float>(cos_table);
          view.rgb[pixel] = shade(table_color, ambient + (1.0 - ambient) * key * cos_table, tint);
        }
      }
    }
  }
};

Vec3 RenderedView::back_project(int u, int v, double depth) const {
  const Intrinsics& in = camera.intrinsics;
  return {(u - in.cx) * depth / in.fx, (v - in.cy) * depth / in.fy, depth};
}

Renderer::Renderer(const Scene& scene, const RenderParams& params)
    : impl_(std::make_unique<Impl>(scene, params)) {}

Renderer::~Renderer() = default;

void Renderer::set_light(const Light& light) {
  check_light(light);
  impl_->params.light = light;
}

void Renderer::set_appearance(std::size_t object, std::shared_ptr<const Appearance> look) {
  if (object >= impl_->objects.size()) {
    throw Error("rig: no scene object " + std::to_string(object) + " to give an appearance");
  }
  if (!look) throw Error("rig: scene object " + std::to_string(object) + ": no appearance");
  try {
    check_appearance(impl_->objects[object].model->mesh, *look);
  } catch (const Error& e) {
    throw Error("rig: scene object " + std::to_string(object) + ": " + e.what());
  }
  impl_->objects[object].look = std::move(look);
}

Light warm_light() {
  // An incandescent lamp's light next to daylight: red kept, green and blue cut; and dimmer.
  return {0.8, {1.0, 0.86, 0.68}};
}

RenderedView Renderer::render(const Camera& camera) const {
  RenderedView view;
  render(camera, view);
  return view;
}

void Renderer::render(const Camera& camera, RenderedView& view) const {
  check_intrinsics(camera.intrinsics);
  if (!camera.T_world_camera.allFinite()) throw Error("rig: camera pose is not finite");
  view.camera = camera;
  const std::size_t pixels =
      static_cast<std::size_t>(camera.intrinsics.width) * camera.intrinsics.height;
  view.depth_m.assign(pixels, 0.0);
  view.label.assign(pixels, kLabelNothing);
  view.cos_incidence.assign(pixels, 0.0f);
  view.rgb.assign(pixels, Rgb8{});
  const std::array<int, 4> rect = impl_->object_rectangle(camera);
  view.rays_cast = static_cast<std::size_t>(rect[1] - rect[0]) * (rect[3] - rect[2]);
  const int height = camera.intrinsics.height;
  const int threads = std::min(impl_->params.threads, height);
  if (threads <= 1) {
    impl_->render_rows(camera, rect, 0, height, view);
    return;
  }
  std::vector<std::thread> workers;
  for (int k = 0; k < threads; ++k) {
    const int begin = height * k / threads, end = height * (k + 1) / threads;
    workers.emplace_back([&, begin, end] { impl_->render_rows(camera, rect, begin, end, view); });
  }
  for (std::thread& worker : workers) worker.join();
}

RenderedView render_view(const Scene& scene, const Camera& camera, const RenderParams& params) {
  return Renderer(scene, params).render(camera);
}

}  // namespace fruitmesh::rig
