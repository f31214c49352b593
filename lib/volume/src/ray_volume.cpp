#include "fruitmesh/volume/ray_volume.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <thread>
#include <vector>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/detail/embree.hpp"

namespace fruitmesh {
namespace {

/// A surface crossing: depth along the ray (double, from the triangle's plane) and whether the
/// triangle faces the ray (+1: its normal points along the ray, -1: against).
struct Crossing {
  double t = 0;
  int facing = 0;
};

/// Embree passes the intersect context to the filter; the list of triangles hit rides behind
/// it.
struct CollectContext {
  RTCIntersectContext context;  // first member: Embree sees only this part
  std::vector<unsigned>* triangles = nullptr;
};

/// Records every candidate hit and rejects it, so that traversal goes on to the next one: one
/// ray yields all its crossings.
void collect_hit(const RTCFilterFunctionNArguments* args) {
  auto* context = reinterpret_cast<CollectContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    context->triangles->push_back(RTCHitN_primID(args->hit, args->N, i));
    args->valid[i] = 0;
  }
}

/// The hit offsets, in cells, tried on a ray whose crossing count is odd: small enough to stay
/// in the cell's integral, irregular enough not to line up with mesh edges again.
constexpr double kRetryOffsets[3][2] = {{1.1e-3, 0.7e-3}, {-2.3e-3, 1.9e-3}, {0.5e-3, -3.1e-3}};

/// Directions of the inside vote: a Fibonacci spiral over the sphere, rotated off the axes so
/// that none runs along a coordinate axis or plane of an axis-aligned mesh.
Vec3 vote_direction(int k, int count) {
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  const double z = 1.0 - 2.0 * (k + 0.5) / count;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double phi = golden * k + 0.3;
  return Vec3(r * std::cos(phi), r * std::sin(phi), z).normalized();
}

}  // namespace

struct RayCaster::Impl {
  std::unique_ptr<detail::EmbreeDevice> device;
  RTCScene scene = nullptr;
  Vec3 centre = Vec3::Zero();        ///< bounding-box centre, subtracted from every vertex
  Eigen::AlignedBox3d local_bounds;  ///< bounds relative to centre
  std::vector<Vec3> vertices;        ///< relative to centre, double
  std::vector<Triangle> faces;
  double scale = 0;  ///< bounding-box diagonal, metres

  ~Impl() {
    if (scene != nullptr) rtcReleaseScene(scene);
  }

  /// Every crossing of the ray, sorted, one per place the surface is crossed: hits of the same
  /// triangle twice, and hits of several triangles at one edge or vertex with the same facing,
  /// count once.
  std::vector<Crossing> crossings(const Vec3& origin, const Vec3& direction) const {
    std::vector<unsigned> triangles;
    CollectContext context;
    rtcInitIntersectContext(&context.context);
    context.triangles = &triangles;
    RTCRayHit ray = detail::embree_ray(origin, direction);
    rtcIntersect1(scene, &context.context, &ray);

    std::sort(triangles.begin(), triangles.end());
    triangles.erase(std::unique(triangles.begin(), triangles.end()), triangles.end());
    std::vector<Crossing> out;
    out.reserve(triangles.size());
    for (const unsigned id : triangles) {
      const Triangle& f = faces[id];
      const Vec3& a = vertices[f[0]];
      const Vec3 normal = (vertices[f[1]] - a).cross(vertices[f[2]] - a);
      const double denominator = normal.dot(direction);
      // Edge-on triangles (the ray lies in their plane) cross nothing: their neighbours do.
      if (!(std::abs(denominator) > 1e-12 * normal.norm())) continue;
      const double t = detail::ray_plane_depth(a, normal, origin, direction);
      if (t < 0) continue;  // Embree's float ray can meet a triangle the double ray has passed
      out.push_back({t, denominator > 0 ? 1 : -1});
    }
    std::sort(out.begin(), out.end(), [](const Crossing& x, const Crossing& y) {
      return x.t != y.t ? x.t < y.t : x.facing < y.facing;
    });
    // One crossing through an edge or vertex is reported by every triangle there; they share
    // the depth to within rounding of the plane solves (a few ulps of the scale).
    const double same_place = 1e-12 * scale;
    std::vector<Crossing> merged;
    merged.reserve(out.size());
    for (const Crossing& c : out) {
      if (!merged.empty() && merged.back().facing == c.facing &&
          c.t - merged.back().t <= same_place) {
        continue;
      }
      merged.push_back(c);
    }
    return merged;
  }

  /// Inside length along +z through (x, y), or a negative value for an odd crossing count.
  double inside_length(double x, double y) const {
    const Vec3 origin(x, y, local_bounds.min().z() - 0.01 * scale);
    const std::vector<Crossing> hits = crossings(origin, Vec3::UnitZ());
    if (hits.size() % 2 != 0) return -1;
    double length = 0;
    for (std::size_t i = 0; i + 1 < hits.size(); i += 2) length += hits[i + 1].t - hits[i].t;
    return length;
  }
};

RayCaster::RayCaster(const Mesh& mesh, int threads) : impl_(std::make_unique<Impl>()) {
  if (mesh.faces.empty()) throw Error("ray casting needs a mesh with faces");
  if (threads < 1) throw Error("ray casting: thread count must be at least 1");
  Impl& m = *impl_;
  Eigen::AlignedBox3d bounds;
  for (const Triangle& f : mesh.faces) {
    for (const std::uint32_t v : f) {
      if (v >= mesh.vertices.size()) throw Error("ray casting: a face refers to a missing vertex");
      if (!mesh.vertices[v].allFinite()) throw Error("ray casting: a vertex is not finite");
      bounds.extend(mesh.vertices[v]);
    }
  }
  m.centre = bounds.center();
  m.scale = bounds.diagonal().norm();
  if (!(m.scale > 0)) throw Error("ray casting: every vertex of the mesh is at one point");
  m.vertices.reserve(mesh.vertices.size());
  for (const Vec3& v : mesh.vertices) m.vertices.push_back(v - m.centre);
  m.faces = mesh.faces;
  m.local_bounds = Eigen::AlignedBox3d(bounds.min() - m.centre, bounds.max() - m.centre);

  m.device = std::make_unique<detail::EmbreeDevice>(threads, "ray casting");
  m.scene = detail::new_robust_scene(m.device->get());
  RTCGeometry geometry =
      detail::new_triangle_geometry(m.device->get(), m.vertices, m.faces, "ray casting");
  rtcSetGeometryIntersectFilterFunction(geometry, collect_hit);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(m.scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(m.scene);
}

RayCaster::~RayCaster() = default;

RayVolumeResult RayCaster::volume(const RayVolumeParams& params) const {
  if (params.resolution < 1) throw Error("ray volume: resolution must be at least 1");
  if (params.threads < 1) throw Error("ray volume: thread count must be at least 1");
  const Impl& m = *impl_;
  const Vec3 extent = m.local_bounds.sizes();
  const double longer = std::max(extent.x(), extent.y());
  if (!(longer > 0)) throw Error("ray volume: the mesh has no extent across the rays");
  // Each side is cut into a whole number of cells that tile it exactly (cells are square up to
  // that rounding), so the grid covers the footprint and nothing more.
  auto cells = [&](double side) {
    return static_cast<std::size_t>(
        std::max(1.0, std::round(side / longer * static_cast<double>(params.resolution))));
  };
  const std::size_t nx = cells(extent.x());
  const std::size_t ny = cells(extent.y());
  const double cell_x = extent.x() > 0 ? extent.x() / static_cast<double>(nx) : longer;
  const double cell_y = extent.y() > 0 ? extent.y() / static_cast<double>(ny) : longer;
  const double x0 = m.local_bounds.min().x();
  const double y0 = m.local_bounds.min().y();

  struct Row {
    double length = 0;
    std::size_t hit = 0, odd = 0;
  };
  std::vector<Row> rows(ny);
  auto run_rows = [&](std::size_t first, std::size_t step) {
    for (std::size_t j = first; j < ny; j += step) {
      Row& row = rows[j];
      for (std::size_t i = 0; i < nx; ++i) {
        const double x = x0 + (static_cast<double>(i) + 0.5) * cell_x;
        const double y = y0 + (static_cast<double>(j) + 0.5) * cell_y;
        double length = m.inside_length(x, y);
        for (const auto& offset : kRetryOffsets) {
          if (length >= 0) break;
          length = m.inside_length(x + offset[0] * cell_x, y + offset[1] * cell_y);
        }
        if (length < 0) {
          ++row.odd;
        } else if (length > 0) {
          ++row.hit;
          row.length += length;
        }
      }
    }
  };
  const auto workers = static_cast<std::size_t>(params.threads);
  if (workers == 1) {
    run_rows(0, 1);
  } else {
    std::vector<std::thread> pool;
    for (std::size_t w = 0; w < workers; ++w) pool.emplace_back(run_rows, w, workers);
    for (std::thread& t : pool) t.join();
  }

  // Rows are summed in order whatever the thread count, so the result is reproducible.
  RayVolumeResult result;
  result.cell_area_m2 = cell_x * cell_y;
  result.rays = nx * ny;
  double total = 0;
  for (const Row& row : rows) {
    total += row.length;
    result.rays_hit += row.hit;
    result.odd_rays += row.odd;
  }
  result.volume_m3 = total * result.cell_area_m2;
  return result;
}

InsideResult RayCaster::inside(const Vec3& point, const InsideParams& params) const {
  if (params.directions < 1) throw Error("inside test: at least one direction is needed");
  InsideResult result;
  result.directions = params.directions;
  const Vec3 local = point - impl_->centre;
  for (int k = 0; k < params.directions; ++k) {
    if (impl_->crossings(local, vote_direction(k, params.directions)).size() % 2 == 1) {
      ++result.votes_inside;
    }
  }
  result.inside = 2 * result.votes_inside > result.directions;
  return result;
}

RayVolumeResult ray_volume(const Mesh& mesh, const RayVolumeParams& params) {
  return RayCaster(mesh, params.threads).volume(params);
}

bool point_inside(const Mesh& mesh, const Vec3& point, const InsideParams& params) {
  return RayCaster(mesh).inside(point, params).inside;
}

}  // namespace fruitmesh
