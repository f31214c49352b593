#include "fruitmesh/segment/segment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/kdtree.hpp"
#include "fruitmesh/core/voxel.hpp"

namespace fruitmesh {

PointCloud select_points(const PointCloud& cloud, const std::vector<std::size_t>& indices) {
  cloud.check_consistent();
  PointCloud out;
  out.points.reserve(indices.size());
  for (std::size_t i : indices) {
    if (i >= cloud.size()) {
      throw Error("select_points: index " + std::to_string(i) + " out of range for " +
                  std::to_string(cloud.size()) + " points");
    }
    out.points.push_back(cloud.points[i]);
    if (cloud.has_normals()) out.normals.push_back(cloud.normals[i]);
    if (cloud.has_colors()) out.colors.push_back(cloud.colors[i]);
  }
  return out;
}

namespace {

// Composes index maps: the entries of `outer` picked by `inner`.
std::vector<std::size_t> compose(const std::vector<std::size_t>& outer,
                                 const std::vector<std::size_t>& inner) {
  std::vector<std::size_t> out;
  out.reserve(inner.size());
  for (std::size_t i : inner) out.push_back(outer[i]);
  return out;
}

double axis_distance_m(const PointCloud& cloud, const std::vector<std::size_t>& cluster) {
  Vec3 centroid = Vec3::Zero();
  for (std::size_t i : cluster) centroid += cloud.points[i];
  centroid /= static_cast<double>(cluster.size());
  return std::hypot(centroid.x(), centroid.y());
}

// The plane of each fruit point over itself and its first k - 1 fruit neighbours. A fruit
// row is its row among the statistical filter's survivors with the removed points left out,
// in the same order; where none of the first k - 1 of that row was removed, the two rows begin
// alike and the veil filter's plane (fitted on the survivors' rows) is this one to the bit.
std::vector<LocalPlane> fruit_planes(const std::vector<Vec3>& fruit,
                                     const NeighborLists& fruit_neighbors,
                                     const NeighborLists& sor_neighbors,
                                     const std::vector<std::size_t>& fruit_in_sor,
                                     const std::vector<LocalPlane>& sor_planes, std::size_t k) {
  std::vector<bool> in_fruit(sor_neighbors.size(), false);
  for (std::size_t s : fruit_in_sor) in_fruit[s] = true;
  std::vector<LocalPlane> planes(fruit.size());
  for (std::size_t f = 0; f < fruit.size(); ++f) {
    const std::size_t s = fruit_in_sor[f];
    const std::size_t begin = sor_neighbors.row_begin(s);
    const std::size_t end = std::min(sor_neighbors.row_end(s), begin + (k - 1));
    bool unchanged = true;
    for (std::size_t j = begin; j < end && unchanged; ++j) {
      unchanged = in_fruit[sor_neighbors.indices[j]];
    }
    planes[f] = unchanged ? sor_planes[s] : fit_local_plane(fruit, fruit_neighbors, f, k);
  }
  return planes;
}

}  // namespace

SegmentResult segment_fruit(const PointCloud& cloud, const SegmentParams& params) {
  SegmentResult result;
  result.points.input = cloud.size();
  try {
    result.plane = fit_plane(cloud, params.plane);
  } catch (const Error& e) {
    throw Error(std::string("segmentation: no placement plane (") + e.what() + ")");
  }
  result.points.plane = result.plane.inliers.size();

  // The fruit side is the camera side: the plane normal points to the camera (d > 0).
  result.margin_m = std::max(params.margin_sigma * result.plane.sigma_m, params.margin_floor_m);
  std::vector<std::size_t> above;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (result.plane.plane.signed_distance_m(cloud.points[i]) > result.margin_m) {
      above.push_back(i);
    }
  }
  result.points.above = above.size();
  if (params.thin_cell_m > 0.0 && !above.empty()) {
    // One point per cell before the neighbourhood stages: their cost follows the point
    // count, and a close camera samples the fruit far finer than the volume needs.
    std::vector<Vec3> above_points;
    above_points.reserve(above.size());
    for (std::size_t i : above) above_points.push_back(cloud.points[i]);
    above = compose(above, voxel_thin(above_points, params.thin_cell_m, VoxelPick::kCentral));
  }
  result.points.thinned = above.size();
  if (above.empty()) {
    throw Error("segmentation: no points above the placement plane (" +
                std::to_string(cloud.size()) + " points, " + std::to_string(result.points.plane) +
                " on the plane)");
  }
  const auto too_few = [&](std::size_t count, const char* where) {
    return Error("segmentation: too few fruit points (" + std::to_string(count) + " " + where +
                 ", need " + std::to_string(params.min_fruit_points) + ")");
  };
  if (above.size() <= params.outliers.k || above.size() < params.min_fruit_points) {
    throw too_few(above.size(), "above the plane");
  }

  // One neighbour search above the plane serves the outlier filter, the veil filter's normals
  // and, through fruit_neighbors, later smoothing: each stage uses the survivors among these
  // neighbours instead of searching again (docs/pipeline.md, section 3).
  const PointCloud above_cloud = select_points(cloud, above);
  const std::size_t veil_others = params.veil.k > 0 ? params.veil.k - 1 : 0;
  const std::size_t k = std::max({params.outliers.k, veil_others, params.neighbors_k});
  const NeighborLists above_neighbors = knn_lists(above_cloud.points, k);

  // Statistical outlier removal (eqs. 1-3) on everything above the plane.
  const OutlierResult filtered = remove_statistical_outliers(above_neighbors, params.outliers);
  result.points.outliers_removed = filtered.removed;
  const std::vector<std::size_t> sor_kept = compose(above, filtered.kept);
  // Veil points (flying pixels) come in sheets, which the statistical filter keeps.
  const NeighborLists sor_neighbors = restrict_lists(above_neighbors, filtered.kept);
  const VeilResult veil =
      remove_veil_points(select_points(cloud, sor_kept), sor_neighbors, params.veil);
  result.points.veil_removed = veil.removed;
  const std::vector<std::size_t> kept = compose(sor_kept, veil.kept);
  const PointCloud kept_cloud = select_points(cloud, kept);

  const ClusterResult clusters = euclidean_clusters(kept_cloud, params.clusters);
  if (clusters.clusters.empty()) {
    throw Error("segmentation: no points above the placement plane form a cluster (" +
                std::to_string(kept.size()) + " scattered points, a cluster needs " +
                std::to_string(params.clusters.min_points) + ")");
  }
  // The fruit: of the clusters big enough to be one, the nearest the optical axis.
  std::size_t best = clusters.clusters.size();
  double best_distance = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < clusters.clusters.size(); ++c) {
    if (clusters.clusters[c].size() < params.min_fruit_points) continue;
    const double d = axis_distance_m(kept_cloud, clusters.clusters[c]);
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  if (best == clusters.clusters.size()) {  // clusters are sorted largest first
    throw too_few(clusters.clusters.front().size(), "in the largest cluster");
  }
  result.fruit_indices = compose(kept, clusters.clusters[best]);
  const std::vector<std::size_t> fruit_in_sor = compose(veil.kept, clusters.clusters[best]);
  result.fruit_neighbors = restrict_lists(above_neighbors, compose(filtered.kept, fruit_in_sor));
  result.points.fruit = result.fruit_indices.size();
  result.other_clusters = clusters.clusters.size() - 1;
  result.fruit_axis_distance_m = best_distance;
  result.fruit = select_points(cloud, result.fruit_indices);
  if (!veil.planes.empty()) {
    result.fruit_planes = fruit_planes(result.fruit.points, result.fruit_neighbors, sor_neighbors,
                                       fruit_in_sor, veil.planes, params.veil.k);
  }
  return result;
}

}  // namespace fruitmesh
