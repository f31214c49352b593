#include "fruitmesh/register/template.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/core/rest.hpp"
#include "voxels.hpp"

namespace fruitmesh {
namespace {

using detail::voxelize;
using detail::Voxelized;

// Two rests whose down directions are closer than this are one (core/rest.hpp's default merge).
constexpr double kSameRestRad = 0.02;

// Area-uniform surface samples, about one per spacing^2, with the face normals.
void sample_surface(const Mesh& mesh, double spacing, std::uint64_t seed, std::vector<Vec3>& points,
                    std::vector<Vec3>& normals, double& area) {
  std::vector<double> cumulative(mesh.faces.size(), 0.0);
  area = 0.0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const Triangle& t = mesh.faces[f];
    area += 0.5 * (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                      .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]])
                      .norm();
    cumulative[f] = area;
  }
  if (!(area > 0.0)) throw Error("template mesh has no area");
  const auto count = static_cast<std::size_t>(std::ceil(area / (spacing * spacing)));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  points.reserve(count);
  normals.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double r = uniform(rng) * area;
    const std::size_t f = static_cast<std::size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin());
    const Triangle& t = mesh.faces[std::min(f, mesh.faces.size() - 1)];
    const Vec3& a = mesh.vertices[t[0]];
    const Vec3& b = mesh.vertices[t[1]];
    const Vec3& c = mesh.vertices[t[2]];
    double u = uniform(rng), v = uniform(rng);
    if (u + v > 1.0) {
      u = 1.0 - u;
      v = 1.0 - v;
    }
    const Vec3 n = (b - a).cross(c - a);
    if (n.norm() == 0.0) continue;  // degenerate face: no direction to give
    points.push_back(a + u * (b - a) + v * (c - a));
    normals.push_back(n.normalized());
  }
}

}  // namespace

PoseTemplate::PoseTemplate(const Mesh& mesh, const TemplateParams& params)
    : params_(params), dense_({}), coarse_({}) {
  if (mesh.faces.empty()) throw Error("template mesh has no faces");
  for (const Triangle& t : mesh.faces) {
    for (std::uint32_t i : t) {
      if (i >= mesh.vertices.size()) throw Error("template mesh: face index out of range");
    }
  }
  for (const Vec3& v : mesh.vertices) {
    if (!v.allFinite()) throw Error("template mesh has a NaN or infinite vertex");
  }
  Vec3 lo = mesh.vertices.front(), hi = lo;
  for (const Vec3& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  diameter_m_ = (hi - lo).norm();
  if (!(diameter_m_ > 0.0) || !std::isfinite(diameter_m_)) {
    throw Error("template mesh has no extent");
  }
  derive_spacings();
  std::vector<Vec3> points, normals;
  sample_surface(mesh, dense_spacing_m_, params.seed, points, normals, area_m2_);
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  // An open template encloses no solid: its surface samples' mean stands for the centroid.
  centroid_ = solid_centroid(mesh).value_or(mean);
  if (params.solid_volume && analyze_topology(mesh).closed) {
    solid_volume_m3_ = std::abs(signed_volume_m3(mesh));
  }
  Mat3 cov = Mat3::Zero();
  for (const Vec3& p : points) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
  axes_.col(0) = eig.eigenvectors().col(2);
  axes_.col(1) = eig.eigenvectors().col(1);
  axes_.col(2) = axes_.col(0).cross(axes_.col(1));
  Vec3 lo_axes = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi_axes = -lo_axes;
  for (const Vec3& q : points) {
    const Vec3 c = axes_.transpose() * (q - mean);
    lo_axes = lo_axes.cwiseMin(c);
    hi_axes = hi_axes.cwiseMax(c);
  }
  extents_m_ = hi_axes - lo_axes;
  for (const Vec3& q : points) radius_m_ = std::max(radius_m_, (q - centroid_).norm());
  Voxelized features = voxelize(points, &normals, feature_spacing_m_);
  feature_normals_ = features.normals;
  // Rests sought on the feature points (few, so the descents are cheap), each then rolled to
  // its exact rest on the mesh's vertices, whose support function is the mesh's own.
  for (const Vec3& coarse :
       fruitmesh::rest_directions(features.points, centroid_, params.rest_starts, kSameRestRad)) {
    const Vec3 d = roll_to_rest(mesh.vertices, centroid_, coarse);
    if (std::none_of(rest_directions_.begin(), rest_directions_.end(),
                     [&](const Vec3& e) { return e.dot(d) > std::cos(kSameRestRad); })) {
      rest_directions_.push_back(d);
      rest_heights_m_.push_back(rest_height(mesh.vertices, centroid_, d));
    }
  }
  index(std::move(points), std::move(normals), std::move(features.points));
  if (params.fpfh) {
    FeatureParams fp;
    fp.radius_m = params.fpfh_radius_factor * feature_spacing_m_;
    features_ = compute_fpfh(coarse_, feature_normals_, fp);
  }
}

void PoseTemplate::derive_spacings() {
  dense_spacing_m_ = params_.dense_spacing_factor * diameter_m_;
  feature_spacing_m_ = params_.feature_spacing_factor * diameter_m_;
  pair_spacing_m_ = params_.pair_spacing_factor * diameter_m_;
}

void PoseTemplate::index(std::vector<Vec3> dense_points, std::vector<Vec3> dense_normals,
                         std::vector<Vec3> feature_points) {
  coarse_ = KdTree(std::move(feature_points));
  const Voxelized pair_points = voxelize(coarse_.points(), &feature_normals_, pair_spacing_m_);
  PpfParams pp;
  pp.distance_step_m = pair_spacing_m_;
  pp.cluster_distance_m = pair_spacing_m_;
  ppf_ = std::make_unique<PpfModel>(pair_points.points, pair_points.normals, pp);
  dense_ = KdTree(std::move(dense_points));
  dense_normals_ = std::move(dense_normals);
}

}  // namespace fruitmesh
