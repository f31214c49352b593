#include "fruitmesh/rig/pile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <set>
#include <utility>

#include "embree_scene.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/rig/camera.hpp"
#include "random.hpp"

namespace fruitmesh::rig {
namespace {

/// Height above the pile's top from which a fruit starts to fall (any positive value works;
/// a centimetre keeps the rays short).
constexpr double kDropHeightM = 0.01;
/// First lift after an edge crossing, doubled until the crossing is gone. Crossings the vertex
/// casts miss are edge-edge contacts between facets, far below a millimetre deep.
constexpr double kFirstLiftM = 1e-5;
constexpr int kMaxLifts = 40;

struct FruitShape {
  MassProperties mass;
  LyingPose pose;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;  ///< each undirected edge once
};

std::vector<std::pair<std::uint32_t, std::uint32_t>> unique_edges(const Mesh& mesh) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (const Triangle& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = f[k], b = f[(k + 1) % 3];
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  }
  return {edges.begin(), edges.end()};
}

std::vector<Vec3> world_vertices(const Mesh& mesh, const Mat4& T) {
  std::vector<Vec3> out(mesh.vertices.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = transform_point(T, mesh.vertices[i]);
  return out;
}

Eigen::AlignedBox3d box_of(const std::vector<Vec3>& points) {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : points) box.extend(p);
  return box;
}

/// The fruits already on the table, as world-frame geometry.
struct Placed {
  std::vector<std::vector<Vec3>> vertices;
  std::vector<const FruitShape*> shapes;
  std::vector<const Mesh*> meshes;
  double top_z = 0.0;
};

/// How far a fruit placed by T can move along a unit direction, and into what (-1 = the
/// table or nothing, else a placed fruit). Moving down, the table stops it too.
struct Fall {
  double distance = std::numeric_limits<double>::infinity();
  int onto = -1;
};

bool overlaps_across(const Eigen::AlignedBox3d& box, const Vec3& p, const Vec3& direction) {
  // Only a point whose line along `direction` meets the box's cross-section can hit it: the
  // box's extent in the two other coordinates (directions here are axis-aligned).
  for (int a = 0; a < 3; ++a) {
    if (direction[a] != 0.0) continue;
    if (p[a] < box.min()[a] || p[a] > box.max()[a]) return false;
  }
  return true;
}

Fall travel_distance(const Mesh& mesh, const Mat4& T, const Placed& placed,
                     const detail::RayScene* placed_rays,
                     const std::shared_ptr<const detail::EmbreeDevice>& device,
                     const Vec3& direction) {
  const std::vector<Vec3> moving = world_vertices(mesh, T);
  Fall fall;
  if (direction.z() < 0.0) {
    for (const Vec3& v : moving) fall.distance = std::min(fall.distance, v.z() / -direction.z());
  }
  if (placed_rays == nullptr) return fall;
  const Eigen::AlignedBox3d moving_box = box_of(moving);
  const Eigen::AlignedBox3d& placed_box = placed_rays->bounds();
  for (const Vec3& v : moving) {  // vertices of the moving fruit onto placed triangles
    if (!overlaps_across(placed_box, v, direction)) continue;
    const detail::RayHit hit = placed_rays->intersect(v, direction, 0.0, fall.distance);
    if (hit.hit() && hit.t < fall.distance) {
      fall.distance = hit.t;
      fall.onto = static_cast<int>(hit.mesh);
    }
  }
  detail::RayScene moving_rays(device);
  moving_rays.add_mesh(moving, mesh.faces);
  moving_rays.commit();
  for (std::size_t k = 0; k < placed.vertices.size(); ++k) {  // placed vertices back into it
    for (const Vec3& w : placed.vertices[k]) {
      if (!overlaps_across(moving_box, w, direction)) continue;
      const detail::RayHit hit = moving_rays.intersect(w, -direction, 0.0, fall.distance);
      if (hit.hit() && hit.t < fall.distance) {
        fall.distance = hit.t;
        fall.onto = static_cast<int>(k);
      }
    }
  }
  return fall;
}

/// A placed fruit whose surface the fruit placed by T crosses (an edge of either mesh through a
/// triangle of the other), or -1 when there is none.
int crossed_fruit(const Mesh& mesh, const FruitShape& shape, const Mat4& T, const Placed& placed,
                  const detail::RayScene& placed_rays,
                  const std::shared_ptr<const detail::EmbreeDevice>& device) {
  const std::vector<Vec3> falling = world_vertices(mesh, T);
  const Eigen::AlignedBox3d falling_box = box_of(falling);
  for (const auto& [a, b] : shape.edges) {
    const detail::RayHit hit = placed_rays.intersect(falling[a], falling[b] - falling[a], 0.0, 1.0);
    if (hit.hit()) return static_cast<int>(hit.mesh);
  }
  detail::RayScene falling_rays(device);
  falling_rays.add_mesh(falling, mesh.faces);
  falling_rays.commit();
  for (std::size_t k = 0; k < placed.vertices.size(); ++k) {
    const std::vector<Vec3>& w = placed.vertices[k];
    for (const auto& [a, b] : placed.shapes[k]->edges) {
      if (!falling_box.contains(w[a]) && !falling_box.contains(w[b])) continue;
      if (falling_rays.occluded(w[a], w[b] - w[a], 0.0, 1.0)) return static_cast<int>(k);
    }
  }
  return -1;
}

Mat4 lifted(Mat4 T, double dz) {
  T(2, 3) += dz;
  return T;
}

/// Of params.candidates seeded drop spots, the rest where the fruit's centroid ends lowest;
/// `fall` tells what it landed on.
Mat4 dropped(const Mesh& mesh, const FruitShape& shape, const Placed& placed,
             const detail::RayScene* placed_rays,
             const std::shared_ptr<const detail::EmbreeDevice>& device, double drop_radius,
             const PileParams& params, detail::Random& rng, Fall& fall) {
  Mat4 best;
  double best_centroid_z = std::numeric_limits<double>::infinity();
  for (int c = 0; c < params.candidates; ++c) {
    const double radius = drop_radius * std::sqrt(rng.uniform());
    const double angle = 2.0 * std::numbers::pi * rng.uniform();
    const double yaw = 2.0 * std::numbers::pi * rng.uniform();
    const Mat4 start =
        lifted(place_on_table(mesh, shape.mass.centroid, shape.pose.R_world_model, yaw,
                              radius * std::cos(angle), radius * std::sin(angle)),
               placed.top_z + kDropHeightM);
    const Fall f = travel_distance(mesh, start, placed, placed_rays, device, Vec3(0, 0, -1));
    const Mat4 rest = lifted(start, -f.distance + (f.onto >= 0 ? params.clearance_m : 0));
    const double centroid_z = transform_point(rest, shape.mass.centroid).z();
    if (centroid_z < best_centroid_z) {
      best_centroid_z = centroid_z;
      best = rest;
      fall = f;
    }
  }
  return best;
}

/// The next fruit of a row along x: lying on the table with a seeded yaw, placed beyond the
/// row's end and slid back along -x until it is `gap` from the fruit it meets.
Mat4 next_in_row(const Mesh& mesh, const FruitShape& shape, const Placed& placed,
                 const detail::RayScene* placed_rays,
                 const std::shared_ptr<const detail::EmbreeDevice>& device, double largest_extent,
                 double gap, detail::Random& rng) {
  const double yaw = 2.0 * std::numbers::pi * rng.uniform();
  Mat4 T = place_on_table(mesh, shape.mass.centroid, shape.pose.R_world_model, yaw, 0.0, 0.0);
  if (placed_rays == nullptr) return T;
  const double row_end = placed_rays->bounds().max().x();
  T(0, 3) += row_end - box_of(world_vertices(mesh, T)).min().x() + largest_extent;
  const Fall slide = travel_distance(mesh, T, placed, placed_rays, device, Vec3(-1, 0, 0));
  // A fruit whose outline misses the row's (a narrow one beside a wide one) stops where its
  // box is `gap` from the row's end.
  T(0, 3) -= std::isfinite(slide.distance) ? slide.distance - gap : largest_extent - gap;
  return T;
}

}  // namespace

PileResult build_pile(const std::vector<const Mesh*>& fruits, const PileParams& params) {
  if (fruits.empty()) throw Error("pile: no fruit to drop");
  if (params.candidates < 1 || !(params.drop_radius_factor >= 0.0) || !(params.clearance_m > 0.0) ||
      !(params.row_gap_m >= 0.0)) {
    throw Error(
        "pile: needs at least one candidate, a non-negative drop radius and row gap and a "
        "positive clearance");
  }
  // Shapes, computed once per distinct mesh (copies in a pile share theirs).
  std::map<const Mesh*, FruitShape> shapes;
  double largest_extent = 0.0;
  for (const Mesh* mesh : fruits) {
    if (mesh == nullptr) throw Error("pile: null mesh");
    if (shapes.count(mesh) != 0) continue;
    // Each fruit falls in its exact rest on a level table (the grid pose rolled downhill), as
    // a fruit dropped on a table comes to lie.
    LyingPoseParams lying = params.lying;
    lying.settle = true;
    FruitShape shape{mass_properties(*mesh), lying_pose(*mesh, lying), unique_edges(*mesh)};
    for (const Vec3& v : mesh->vertices) {
      const Vec3 p = shape.pose.R_world_model * (v - shape.mass.centroid);
      largest_extent = std::max(largest_extent, 2.0 * std::hypot(p.x(), p.y()));
    }
    shapes.emplace(mesh, std::move(shape));
  }
  const double drop_radius =
      params.drop_radius_factor * largest_extent * std::sqrt(static_cast<double>(fruits.size()));
  const auto device = std::make_shared<const detail::EmbreeDevice>(params.threads, "rig");
  detail::Random rng(
      detail::mix_seed(params.seed, static_cast<std::uint64_t>(detail::Stream::kPile)));

  PileResult result;
  Placed placed;
  std::unique_ptr<detail::RayScene> placed_rays;
  for (const Mesh* mesh : fruits) {
    const FruitShape& shape = shapes.at(mesh);
    Mat4 best;
    Fall best_fall;
    double gap = 0.0;
    if (params.row_gap_m > 0.0) {
      best = next_in_row(*mesh, shape, placed, placed_rays.get(), device, largest_extent,
                         params.row_gap_m, rng);
    } else {
      best = dropped(*mesh, shape, placed, placed_rays.get(), device, drop_radius, params, rng,
                     best_fall);
      gap = best_fall.onto >= 0 ? params.clearance_m : 0.0;
    }
    for (int k = 0; placed_rays && params.row_gap_m == 0.0; ++k) {
      const int crossed = crossed_fruit(*mesh, shape, best, placed, *placed_rays, device);
      if (crossed < 0) break;
      if (k == kMaxLifts) throw Error("pile: cannot separate a fruit from the pile");
      // Lifted off a fruit it crossed, it now rests on that one (within the lift).
      const double lift = kFirstLiftM * std::ldexp(1.0, k);
      best = lifted(best, lift);
      gap += lift;
      best_fall.onto = crossed;
      ++result.lifts;
    }
    result.T_world_model.push_back(best);
    result.rests_on.push_back(best_fall.onto);
    result.gap_m.push_back(gap);
    placed.vertices.push_back(world_vertices(*mesh, best));
    placed.shapes.push_back(&shape);
    placed.meshes.push_back(mesh);
    placed.top_z = std::max(placed.top_z, box_of(placed.vertices.back()).max().z());
    placed_rays = std::make_unique<detail::RayScene>(device);
    for (std::size_t k = 0; k < placed.vertices.size(); ++k) {
      placed_rays->add_mesh(placed.vertices[k], placed.meshes[k]->faces);
    }
    placed_rays->commit();
  }
  return result;
}

}  // namespace fruitmesh::rig
