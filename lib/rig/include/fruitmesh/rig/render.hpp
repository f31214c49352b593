#pragma once
/// \file
/// Ray-cast rendering of a scene (fruit meshes on a table) by a pinhole depth camera, with
/// Embree. One ray per pixel through the pixel centre; depth is the hit's camera z (distance
/// along the optical axis, not along the ray). Every hit is refined in double against its
/// triangle's plane, so a noise-free point lies on the mesh to about 1e-15 m. The RGB image is
/// registered to the depth image (same intrinsics and pose, as RealSense's depth-aligned colour
/// stream): texture, vertex colours or flat albedo, shaded by a light at the camera.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "fruitmesh/rig/camera.hpp"
#include "fruitmesh/rig/model.hpp"

namespace fruitmesh::rig {

/// A placed model.
struct SceneObject {
  std::shared_ptr<const FruitModel> model;  ///< shared between the copies of a pile
  Mat4 T_world_model = Mat4::Identity();    ///< model coordinates to world coordinates
};

/// Objects above an optional table (the plane z = 0, infinite, seen from above).
struct Scene {
  std::vector<SceneObject> objects;
  bool table = true;                ///< render the table plane z = 0
  Rgb8 table_color{214, 208, 196};  ///< a light matt grey-beige, like a lab bench top
};

/// Per-pixel labels of a rendered view.
inline constexpr std::int32_t kLabelNothing = -1;  ///< the ray hit nothing
inline constexpr std::int32_t kLabelTable = 0;     ///< the table; object k is labelled k + 1

/// The light of the RGB image: a key light at the camera, whose share of the shading falls off
/// with the angle between ray and surface, plus the ambient share (RenderParams::ambient);
/// the shaded colour is then multiplied channel by channel by the light's colour.
struct Light {
  double key = 1.0;                          ///< the key light's strength; 1 is the neutral light's
  std::array<double, 3> rgb{1.0, 1.0, 1.0};  ///< the light's colour and brightness (r, g, b)

  friend bool operator==(const Light&, const Light&) = default;
};

/// A tungsten-like light: a warm tint (red kept, green and blue cut as an incandescent lamp's
/// spectrum does next to daylight's) and a key light dimmer than the neutral one.
Light warm_light();

struct RenderParams {
  int threads = 1;       ///< rows are split over this many threads; 1 keeps benchmarks honest
  double ambient = 0.3;  ///< RGB shading: light that reaches every surface (share, 0..1), so
                         ///< surfaces seen edge-on stay visible instead of going black
  Light light;           ///< the default: neutral white
};

/// What the camera sees, pixel by pixel (row-major, width * height each).
struct RenderedView {
  Camera camera;
  std::vector<double> depth_m;       ///< camera z of the hit, metres; 0 = nothing hit
  std::vector<std::int32_t> label;   ///< kLabelNothing, kLabelTable or object index + 1
  std::vector<float> cos_incidence;  ///< |cos| of the angle between ray and surface normal
  std::vector<Rgb8> rgb;             ///< colour image; black where nothing was hit
  std::size_t rays_cast = 0;         ///< rays sent to Embree (pixels that may see an object)

  int width() const { return camera.intrinsics.width; }
  int height() const { return camera.intrinsics.height; }
  /// Camera-frame point of pixel (u, v) at depth z: z * ((u - cx) / fx, (v - cy) / fy, 1).
  Vec3 back_project(int u, int v, double depth_m) const;
};

/// A scene prepared for rendering (the Embree BVH of its objects in world coordinates); render
/// it from as many cameras as needed.
class Renderer {
 public:
  /// Error if an object has no model, a non-finite pose or an empty mesh.
  explicit Renderer(const Scene& scene, const RenderParams& params = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// The light of the views rendered from now on. Error for a negative or non-finite value.
  void set_light(const Light& light);
  /// How object `object` (scene order) looks in the views rendered from now on, instead of its
  /// model's own appearance: the same geometry in other colours (a maturity stage). Error for
  /// an object index out of range, no appearance, or one that does not fit the object's mesh.
  void set_appearance(std::size_t object, std::shared_ptr<const Appearance> look);

  /// Renders one view. Error unless the camera's intrinsics have a positive image size.
  RenderedView render(const Camera& camera) const;
  /// The same into `view`, reusing its buffers: rendering many views this way saves the page
  /// faults of fresh allocations, a large share of a view's time (docs/results.md, "Measured
  /// choices in the code").
  void render(const Camera& camera, RenderedView& view) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One view of a scene (builds a Renderer; keep one to render many views of the same scene).
RenderedView render_view(const Scene& scene, const Camera& camera, const RenderParams& params = {});

}  // namespace fruitmesh::rig
