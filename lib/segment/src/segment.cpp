#include "fruitmesh/segment/segment.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>
#include <utility>

#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/kdtree.hpp"
#include "fruitmesh/core/normals.hpp"
#include "fruitmesh/core/voxel.hpp"
#include "stats.hpp"

namespace fruitmesh {

Support support_from_name(const std::string& name) {
  if (name == "auto") return Support::kAuto;
  if (name == "table") return Support::kTable;
  if (name == "none") return Support::kNone;
  throw Error("unknown support '" + name + "' (expected auto, table or none)");
}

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

Error too_few(const SegmentParams& params, std::size_t count, const char* where) {
  return Error("segmentation: too few fruit points (" + std::to_string(count) + " " + where +
               ", need " + std::to_string(params.min_fruit_points) + ")");
}

/// The cloud's median viewing ray: the per-axis median of x/z and y/z over at most
/// kRaySample points taken at a regular stride (a median needs no more to settle to a pixel).
Vec3 median_viewing_ray(const PointCloud& cloud) {
  constexpr std::size_t kRaySample = 65536;
  const std::size_t stride = std::max<std::size_t>(1, cloud.size() / kRaySample);
  std::vector<double> xs, ys;
  for (std::size_t i = 0; i < cloud.size(); i += stride) {
    const Vec3& p = cloud.points[i];
    if (p.z() <= 0) continue;  // behind the camera: not a pixel's point
    xs.push_back(p.x() / p.z());
    ys.push_back(p.y() / p.z());
  }
  if (xs.empty()) return Vec3::UnitZ();
  return Vec3(median(xs), median(ys), 1.0).normalized();
}

/// The cloud's extent in the image: its points' x/z and y/z bounds (points in front of the
/// camera only), with a margin of kBorderShare of each span inside which a point touches the
/// border. An object cut by a crop's edge has points there; one the user framed has none.
struct ImageBox {
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  /// The sides of the box (bits: left, right, top, bottom) that p lies at.
  unsigned sides(const Vec3& p) const {
    if (!(p.z() > 0)) return 0;
    const double x = p.x() / p.z(), y = p.y() / p.z();
    return (x <= x0 ? 1u : 0u) | (x >= x1 ? 2u : 0u) | (y <= y0 ? 4u : 0u) | (y >= y1 ? 8u : 0u);
  }
};
constexpr unsigned kAllSides = 15;
constexpr double kBorderShare = 0.01;  // a pixel or two of a crop some hundred pixels wide

/// The bounds of points' x/z and y/z, the image extent they cover.
struct AngularBounds {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  void add(const Vec3& p) {
    x0 = std::min(x0, p.x() / p.z());
    x1 = std::max(x1, p.x() / p.z());
    y0 = std::min(y0, p.y() / p.z());
    y1 = std::max(y1, p.y() / p.z());
  }
};

ImageBox image_box(const PointCloud& cloud) {
  AngularBounds b;
  for (const Vec3& p : cloud.points) {
    if (p.z() > 0) b.add(p);
  }
  const double mx = kBorderShare * (b.x1 - b.x0), my = kBorderShare * (b.y1 - b.y0);
  return {b.x0 + mx, b.x1 - mx, b.y0 + my, b.y1 - my};
}

/// Closest approach of the ray from the camera along unit `ray` to the cluster's points.
double ray_distance_m(const PointCloud& cloud, const std::vector<std::size_t>& cluster,
                      const Vec3& ray) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i : cluster) {
    const Vec3& p = cloud.points[i];
    best = std::min(best, (p - p.dot(ray) * ray).squaredNorm());
  }
  return std::sqrt(best);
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

/// The table's noise band at each depth, as measured on the table itself. A depth camera's
/// noise grows with distance (along the ray as z^2 for the triangulating SR300 and D400; across
/// a tilted table, the incidence changes that), so on a table seen from 0.4 to 1.2 m it grows
/// several-fold and one band for all depths lets the near or far table through as objects.
/// The inliers (at most kBandSample at a regular stride) are sorted by depth into kDepthBins
/// equal groups; each group's robust sigma (1.4826 MAD of its residuals) gives a point of
/// log sigma against log z, and a least-squares line through them the law
/// sigma(z) = sigma_ref (z / z_ref)^p, with z_ref the median depth and p kept within
/// [0, kMaxExponent]. When the inliers span less than kMinDepthSpan in log depth (a table seen
/// square-on lies at one depth) the law is flat: p = 0, sigma_ref the whole set's sigma, the
/// plane's own. The band is margin_sigma sigma(z), floored at margin_floor_m.
class TableBand {
 public:
  TableBand(const PointCloud& cloud, const PlaneResult& plane, const SegmentParams& params)
      : plane_(plane.plane), k_(params.margin_sigma), floor_(params.margin_floor_m) {
    if (plane.inliers.empty()) return;
    // A median of this many settles to a fraction of a percent; a frame's table has a million.
    constexpr std::size_t kBandSample = 65536;
    const std::size_t stride = std::max<std::size_t>(1, plane.inliers.size() / kBandSample);
    std::vector<std::pair<double, double>> zr;  // depth, residual
    for (std::size_t k = 0; k < plane.inliers.size(); k += stride) {
      const Vec3& p = cloud.points[plane.inliers[k]];
      zr.emplace_back(p.z(), plane_.signed_distance_m(p));
    }
    constexpr std::size_t kDepthBins = 8, kMinBinPoints = 200;
    const std::size_t per_bin = zr.size() / kDepthBins;
    // Only ranks are read, never a full order: the bins' bounds, their middles, the median and
    // the tenths, each put in place by selection (the same elements a sort would put there).
    std::vector<std::size_t> ranks = {zr.size() / 10, zr.size() / 2,
                                      zr.size() - 1 - zr.size() / 10};
    for (std::size_t b = 0; b < kDepthBins; ++b) {
      ranks.push_back(b * per_bin);
      ranks.push_back(b * per_bin + per_bin / 2);
    }
    ranks.push_back(kDepthBins * per_bin);
    select_ranks(zr, ranks);
    z_ref_ = zr[zr.size() / 2].first;  // the upper median
    sigma_ref_ = robust_sigma(zr, 0, zr.size());
    constexpr double kMinDepthSpan = 0.1;  // log units: the nearest and farthest tenth of the
                                           // inliers 10% apart in depth
    const double span =
        std::log(zr[zr.size() - 1 - zr.size() / 10].first / zr[zr.size() / 10].first);
    if (per_bin < kMinBinPoints || !(span >= kMinDepthSpan) || !(zr.front().first > 0)) return;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t b = 0; b < kDepthBins; ++b) {
      const std::size_t begin = b * per_bin, end = begin + per_bin;
      const double x = std::log(zr[(begin + end) / 2].first / z_ref_);
      const double y = std::log(std::max(robust_sigma(zr, begin, end), 1e-12));
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
    }
    const double n = kDepthBins;
    const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    constexpr double kMaxExponent = 3.0;  // beyond any camera's law: a bound on a noisy fit
    exponent_ = std::clamp(std::isfinite(slope) ? slope : 0.0, 0.0, kMaxExponent);
    sigma_ref_ = std::exp((sy - exponent_ * sx) / n);  // the line's value at z_ref
  }

  /// The band's half-width at depth z.
  double margin_at_depth_m(double z) const { return std::max(k_ * sigma_ref_ * growth(z), floor_); }
  /// The band's half-width at point p's depth.
  double margin_m(const Vec3& p) const { return margin_at_depth_m(p.z()); }
  /// At the reference depth: SegmentResult::margin_m.
  double reference_margin_m() const { return std::max(k_ * sigma_ref_, floor_); }
  bool above(const Vec3& p) const { return plane_.signed_distance_m(p) > margin_m(p); }
  bool behind(const Vec3& p) const { return plane_.signed_distance_m(p) < -margin_m(p); }

 private:
  double growth(double z) const {
    return exponent_ == 0.0 || !(z > 0) ? 1.0 : std::pow(z / z_ref_, exponent_);
  }
  /// Reorders zr so that each rank in `ranks` (< zr.size()) holds the element a sort would put
  /// there, with every element before it no greater and every one after it no smaller.
  static void select_ranks(std::vector<std::pair<double, double>>& zr,
                           std::vector<std::size_t> ranks) {
    std::sort(ranks.begin(), ranks.end());
    ranks.erase(std::unique(ranks.begin(), ranks.end()), ranks.end());
    ranks.erase(std::lower_bound(ranks.begin(), ranks.end(), zr.size()), ranks.end());
    select_between(zr, zr.begin(), zr.end(), ranks.begin(), ranks.end());
  }
  /// Multiple selection: the middle rank of [rank_first, rank_last) put in place within
  /// [first, last), then each side's ranks within their side; every element is passed about
  /// log2(ranks) times instead of once per rank.
  static void select_between(std::vector<std::pair<double, double>>& zr,
                             std::vector<std::pair<double, double>>::iterator first,
                             std::vector<std::pair<double, double>>::iterator last,
                             std::vector<std::size_t>::const_iterator rank_first,
                             std::vector<std::size_t>::const_iterator rank_last) {
    if (rank_first == rank_last) return;
    const auto middle = rank_first + (rank_last - rank_first) / 2;
    const auto nth = zr.begin() + static_cast<std::ptrdiff_t>(*middle);
    std::nth_element(first, nth, last);
    select_between(zr, first, nth, rank_first, middle);
    select_between(zr, nth + 1, last, middle + 1, rank_last);
  }
  /// The robust sigma of the residuals of zr[begin, end).
  static double robust_sigma(const std::vector<std::pair<double, double>>& zr, std::size_t begin,
                             std::size_t end) {
    std::vector<double> r;
    r.reserve(end - begin);
    for (std::size_t i = begin; i < end; ++i) r.push_back(zr[i].second);
    return fruitmesh::robust_sigma(r);
  }

  Plane plane_;
  double k_, floor_;
  double z_ref_ = 0, sigma_ref_ = 0, exponent_ = 0;
};

/// What every object's segmentation shares: the plane, the filters' survivors, their
/// neighbour lists and planes, and the clusters.
struct Scene {
  SegmentResult shared;                    ///< plane (its inlier list moved out), counts up to
                                           ///< the filters, margin
  std::vector<std::size_t> plane_inliers;  ///< the plane's inliers, held once for the scene
  std::vector<std::size_t> above;          ///< input indices above the plane (thinned)
  NeighborLists above_neighbors;           ///< one search over `above`
  std::vector<std::size_t> sor_kept_rows;  ///< rows of `above` the outlier filter kept
  NeighborLists sor_neighbors;             ///< above_neighbors restricted to those rows
  VeilResult veil;                         ///< the veil filter over the survivors
  std::vector<std::size_t> kept;           ///< input indices left after both filters
  PointCloud kept_cloud;                   ///< their points
  ClusterResult clusters;                  ///< over kept_cloud, largest first
};

/// A table's plane and, from one pass over the cloud in its noise band, the points in front
/// of the band and the count behind it (auto's test).
struct TableCut {
  PlaneResult plane;
  double margin_m = 0;             ///< the band at the reference depth
  std::vector<std::size_t> above;  ///< input indices in front of the band, increasing
  std::size_t behind = 0;          ///< points behind it
};

TableCut cut_at_table(const PointCloud& cloud, PlaneResult plane, const SegmentParams& params) {
  TableCut cut;
  // The fruit side is the camera side: the plane normal points to the camera (d > 0).
  const TableBand band(cloud, plane, params);
  cut.margin_m = band.reference_margin_m();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (band.above(cloud.points[i])) {
      cut.above.push_back(i);
    } else {
      cut.behind += band.behind(cloud.points[i]);
    }
  }
  cut.plane = std::move(plane);
  return cut;
}

/// The scene on the table `cut` (fitted and cut here when null), or with no table for
/// Support::kNone; kAuto is decided by the callers.
Scene segment_scene(const PointCloud& cloud, const SegmentParams& params, TableCut* cut = nullptr) {
  Scene scene;
  SegmentResult& result = scene.shared;
  result.points.input = cloud.size();
  result.on_table = params.support != Support::kNone;
  std::vector<std::size_t>& above = scene.above;
  if (result.on_table) {
    TableCut own;
    if (!cut) {
      try {
        own = cut_at_table(cloud, fit_plane(cloud, params.plane), params);
      } catch (const Error& e) {
        throw Error(std::string("segmentation: no placement plane (") + e.what() + ")");
      }
      cut = &own;
    }
    result.plane = std::move(cut->plane);
    result.margin_m = cut->margin_m;
    above = std::move(cut->above);
  } else {
    above.resize(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) above[i] = i;
  }
  result.points.plane = result.plane.inliers.size();
  scene.plane_inliers = std::move(result.plane.inliers);  // held once, not once per object
  result.plane.inliers.clear();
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
  if (above.size() <= params.outliers.k || above.size() < params.min_fruit_points) {
    throw too_few(params, above.size(), "above the plane");
  }

  // One neighbour search above the plane serves the outlier filter, the veil filter's normals
  // and, through fruit_neighbors, later smoothing: each stage uses the survivors among these
  // neighbours instead of searching again (docs/pipeline.md, section 3).
  const PointCloud above_cloud = select_points(cloud, above);
  const std::size_t veil_others = params.veil.k > 0 ? params.veil.k - 1 : 0;
  const std::size_t k = std::max({params.outliers.k, veil_others, params.neighbors_k});
  scene.above_neighbors = knn_lists(above_cloud.points, k);

  // Statistical outlier removal (eqs. 1-3) on everything above the plane.
  const OutlierResult filtered =
      remove_statistical_outliers(scene.above_neighbors, params.outliers);
  result.points.outliers_removed = filtered.removed;
  scene.sor_kept_rows = filtered.kept;
  const std::vector<std::size_t> sor_kept = compose(above, filtered.kept);
  // Veil points (flying pixels) come in sheets, which the statistical filter keeps. A cloud
  // seen from all sides was fused from several cameras, whose far sides are seen edge-on from
  // this one's viewpoint but are no flying pixels.
  scene.sor_neighbors = restrict_lists(scene.above_neighbors, filtered.kept);
  const PointCloud sor_cloud = select_points(cloud, sor_kept);
  if (!result.on_table) {
    result.coverage = view_coverage(sor_cloud.points, Vec3::Zero(), params.coverage);
  }
  VeilParams veil = params.veil;
  if (result.coverage.all_sides) veil.max_incidence_deg = 90;
  scene.veil = remove_veil_points(sor_cloud, scene.sor_neighbors, veil);
  result.points.veil_removed = scene.veil.removed;
  scene.kept = compose(sor_kept, scene.veil.kept);
  scene.kept_cloud = select_points(cloud, scene.kept);

  scene.clusters = euclidean_clusters(scene.kept_cloud, params.clusters);
  if (scene.clusters.clusters.empty()) {
    throw Error("segmentation: no points above the placement plane form a cluster (" +
                std::to_string(scene.kept.size()) + " scattered points, a cluster needs " +
                std::to_string(params.clusters.min_points) + ")");
  }
  return scene;
}

/// The object made of `members` (rows of kept_cloud) of cluster `chosen`, with its neighbour
/// lists and planes.
SegmentResult extract_object(const PointCloud& cloud, const Scene& scene,
                             const SegmentParams& params, std::size_t chosen,
                             const std::vector<std::size_t>& members) {
  SegmentResult result = scene.shared;
  result.fruit_indices = compose(scene.kept, members);
  const std::vector<std::size_t> fruit_in_sor = compose(scene.veil.kept, members);
  result.fruit_neighbors =
      restrict_lists(scene.above_neighbors, compose(scene.sor_kept_rows, fruit_in_sor));
  result.points.fruit = result.fruit_indices.size();
  const auto& clusters = scene.clusters.clusters;
  result.other_clusters = clusters.size() - 1;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    if (c != chosen) result.other_points.push_back(clusters[c].size());
  }
  result.fruit = select_points(cloud, result.fruit_indices);
  if (!scene.veil.planes.empty()) {
    result.fruit_planes =
        fruit_planes(result.fruit.points, result.fruit_neighbors, scene.sor_neighbors, fruit_in_sor,
                     scene.veil.planes, params.veil.k);
  }
  return result;
}

}  // namespace

namespace {

SegmentParams with_support(SegmentParams params, Support support) {
  params.support = support;
  return params;
}

/// When no plane passes fit_plane's flatness test, whether the cloud is still a table in its
/// noise: fitted without that test, the plane's residual sigma is at most kFlatRatio times the
/// noise seen in the points' own neighbourhoods (the RMS off the local planes of 20 neighbours,
/// median over at most kNoiseSample points at a regular stride). A table is nearly as flat over
/// its whole as over a neighbourhood, its residual being the noise, of which a neighbourhood's
/// own plane absorbs a part; a fruit's surface bends away from any plane by millimetres while a
/// neighbourhood of it stays flat to its noise. The two ratios lie an order apart
/// (docs/pipeline.md, "Support"); the bound sits between them.
constexpr double kFlatRatio = 3.0;
constexpr std::size_t kNoiseSample = 2048;
constexpr std::size_t kNoiseNeighbours = 20;

bool flat_as_its_noise(const PointCloud& cloud, const PlaneParams& plane_params) {
  PlaneParams relaxed = plane_params;
  relaxed.max_noise_to_extent = std::numeric_limits<double>::infinity();
  PlaneResult plane;
  try {
    plane = fit_plane(cloud, relaxed);
  } catch (const Error&) {
    return false;  // no plane holds the share of points a table would
  }
  const KdTree tree(cloud.points);
  const std::size_t stride = std::max<std::size_t>(1, cloud.size() / kNoiseSample);
  std::vector<double> local_rms;
  Neighbors near;
  for (std::size_t i = 0; i < cloud.size(); i += stride) {
    tree.knn(cloud.points[i], kNoiseNeighbours, near);
    if (near.size() < kNoiseNeighbours) continue;
    // The covariance's smallest eigenvalue is the mean squared residual off the best plane.
    const double smallest =
        smallest_eigenpair(covariance(cloud.points, near.indices).matrix).smallest;
    local_rms.push_back(std::sqrt(std::max(0.0, smallest)));
  }
  if (local_rms.empty()) return false;
  return plane.sigma_m <= kFlatRatio * median(local_rms);
}

/// kAuto's scene: the table's when a placement plane is found with fewer points behind its
/// noise band than in front of it (a table hides what lies behind it, so only the band's own
/// tail is there, matched by the tail in front, while a plane on a fruit's face has the fruit
/// behind it), else the one with no table. A plane with nothing on it is still an error: a
/// table, not a fruit.
Scene auto_scene(const PointCloud& cloud, const SegmentParams& params) {
  PlaneResult plane;
  try {
    plane = fit_plane(cloud, params.plane);
  } catch (const Error& e) {
    if (flat_as_its_noise(cloud, params.plane)) {
      // A table is there, too small for its noise to give a plane: say so, never measure it.
      throw Error(std::string("segmentation: no placement plane (") + e.what() +
                  "; the cloud is as flat as its noise: a table too small or too noisy to fit, "
                  "not a fruit with nothing under it; --support none measures it anyway)");
    }
    return segment_scene(cloud, with_support(params, Support::kNone));
  }
  TableCut cut = cut_at_table(cloud, std::move(plane), params);
  if (cut.behind > cut.above.size()) {
    return segment_scene(cloud, with_support(params, Support::kNone));
  }
  return segment_scene(cloud, with_support(params, Support::kTable), &cut);
}

/// Plane points a side of the object's image must hold to count as table there: a few pixels'
/// worth, beyond the odd stray inlier; a plane found on the fruit itself lies inside its
/// silhouette and has none beyond it.
constexpr std::size_t kTableSidePoints = 10;

/// Whether the plane is seen around the object, as a table under it is: plane points beyond
/// the object's angular box (x/z, y/z) on at least two of its four sides, each within the
/// box's span across that side. A crop with the fruit in its corner still shows table on two
/// sides; a plane found on the fruit's own flank lies within its silhouette, on one side at
/// most. (Falling back to no table on a real table would take the table for fruit, so the
/// test leans toward the table.)
bool table_surrounds(const PointCloud& cloud, const Scene& scene,
                     const std::vector<std::size_t>& members) {
  AngularBounds box;
  for (std::size_t row : members) box.add(scene.kept_cloud.points[row]);
  const double x0 = box.x0, x1 = box.x1, y0 = box.y0, y1 = box.y1;
  std::array<std::size_t, 4> sides{};  // left, right, above, below in the image
  for (std::size_t i : scene.plane_inliers) {
    const Vec3& p = cloud.points[i];
    if (!(p.z() > 0)) continue;
    const double x = p.x() / p.z(), y = p.y() / p.z();
    const bool across_y = y >= y0 && y <= y1, across_x = x >= x0 && x <= x1;
    sides[0] += across_y && x < x0;
    sides[1] += across_y && x > x1;
    sides[2] += across_x && y < y0;
    sides[3] += across_x && y > y1;
  }
  return std::count_if(sides.begin(), sides.end(),
                       [](std::size_t n) { return n >= kTableSidePoints; }) >= 2;
}

/// The object `choice` (or the median viewing ray) picks in `scene` of the input `cloud`: its
/// cluster and members.
std::pair<std::size_t, std::vector<std::size_t>> choose_object(const PointCloud& cloud,
                                                               const Scene& scene,
                                                               const SegmentParams& params,
                                                               const ObjectChoice& choice,
                                                               const Vec3& ray) {
  const auto& clusters = scene.clusters.clusters;
  std::size_t best = clusters.size();
  std::vector<std::size_t> members;
  if (choice.eligible.empty()) {
    // On a table, objects wholly inside the cloud's image come first: a crop framing a fruit
    // cuts its neighbours at its edges, never the fruit. An object at all four sides is the
    // image itself, not cut; with no table the cloud may be the fruit alone, at every side.
    // Among them (or all, when every object is cut) the largest the median ray hits (within
    // the clustering tolerance), else the one it passes nearest.
    std::vector<bool> inside(clusters.size(), !scene.shared.on_table);
    bool any_inside = !scene.shared.on_table;
    if (scene.shared.on_table) {
      const ImageBox box = image_box(cloud);
      for (std::size_t c = 0; c < clusters.size(); ++c) {
        if (clusters[c].size() < params.min_fruit_points) continue;
        unsigned sides = 0;
        for (std::size_t row : clusters[c]) sides |= box.sides(scene.kept_cloud.points[row]);
        inside[c] = sides == 0 || sides == kAllSides;
        any_inside = any_inside || inside[c];
      }
    }
    double best_distance = std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < clusters.size(); ++c) {
      if (clusters[c].size() < params.min_fruit_points) continue;
      if (any_inside && !inside[c]) continue;
      const double d = ray_distance_m(scene.kept_cloud, clusters[c], ray);
      const bool hit = d <= params.clusters.tolerance_m;
      const bool best_hit = best_distance <= params.clusters.tolerance_m;
      // Clusters come largest first, so the first hit is the largest one hit.
      if ((hit && !best_hit) || (!hit && !best_hit && d < best_distance)) {
        best = c;
        best_distance = d;
      }
    }
    if (best == clusters.size()) {
      throw too_few(params, clusters.front().size(), "in the largest cluster");
    }
    return {best, clusters[best]};
  }
  std::size_t best_count = 0;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    std::size_t count = 0;
    for (std::size_t row : clusters[c]) count += choice.eligible[scene.kept[row]] != 0;
    if (count > best_count) {
      best = c;
      best_count = count;
    }
  }
  if (best == clusters.size()) {
    throw Error("segmentation: no object above the placement plane in the region (" +
                std::to_string(clusters.size()) + " objects elsewhere)");
  }
  for (std::size_t row : clusters[best]) {
    if (!choice.only_eligible_points || choice.eligible[scene.kept[row]] != 0) {
      members.push_back(row);
    }
  }
  if (members.size() < params.min_fruit_points) {
    throw too_few(params, members.size(), "of the object in the region");
  }
  return {best, members};
}

}  // namespace

SegmentResult segment_fruit(const PointCloud& cloud, const SegmentParams& params,
                            const ObjectChoice& choice) {
  if (!choice.eligible.empty() && choice.eligible.size() != cloud.size()) {
    throw Error("segmentation: the region marks " + std::to_string(choice.eligible.size()) +
                " points of a " + std::to_string(cloud.size()) + "-point cloud");
  }
  const Vec3 ray = median_viewing_ray(cloud);
  Scene scene =
      params.support == Support::kAuto ? auto_scene(cloud, params) : segment_scene(cloud, params);
  auto [best, members] = choose_object(cloud, scene, params, choice, ray);
  if (params.support == Support::kAuto && scene.shared.on_table &&
      !table_surrounds(cloud, scene, members)) {
    // The plane was found on the fruit itself, not under it.
    scene = segment_scene(cloud, with_support(params, Support::kNone));
    std::tie(best, members) = choose_object(cloud, scene, params, choice, ray);
  }
  SegmentResult result = extract_object(cloud, scene, params, best, members);
  result.fruit_ray_distance_m = ray_distance_m(scene.kept_cloud, members, ray);
  result.plane.inliers = std::move(scene.plane_inliers);
  return result;
}

namespace {

/// Every object of `scene` with at least min_fruit_points points, largest first.
std::vector<SegmentResult> objects_of(const PointCloud& cloud, const Scene& scene,
                                      const SegmentParams& params, const Vec3& ray) {
  const auto& clusters = scene.clusters.clusters;
  std::vector<SegmentResult> objects;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    if (clusters[c].size() < params.min_fruit_points) break;  // largest first
    objects.push_back(extract_object(cloud, scene, params, c, clusters[c]));
    objects.back().fruit_ray_distance_m = ray_distance_m(scene.kept_cloud, clusters[c], ray);
  }
  if (objects.empty()) throw too_few(params, clusters.front().size(), "in the largest cluster");
  return objects;
}

/// The frame's pixels on a grid of every kFrameStride-th column and row: a sample of the image
/// as even as the image itself, on which the table is fitted and its band measured.
constexpr int kFrameStride = 4;

}  // namespace

std::vector<SegmentResult> segment_objects(const PointCloud& cloud, const SegmentParams& params) {
  const Scene scene =
      params.support == Support::kAuto ? auto_scene(cloud, params) : segment_scene(cloud, params);
  return objects_of(cloud, scene, params, median_viewing_ray(cloud));
}

FrameObjects segment_frame_objects(const DepthImage& depth, const SegmentParams& params,
                                   const ColorImage* color, const std::string& color_name) {
  const Intrinsics& in = depth.intrinsics;
  FrameObjects out;
  // One pass over the pixels: how many have depth, and the depth values' range (for the band's
  // table below).
  std::uint16_t lowest = std::numeric_limits<std::uint16_t>::max(), highest = 0;
  for (const std::uint16_t value : depth.pixels) {
    if (value == 0) continue;
    ++out.frame_points;
    lowest = std::min(lowest, value);
    highest = std::max(highest, value);
  }
  const auto whole_frame = [&](const SegmentParams& p) {
    out.cloud = depth_to_cloud_with_pixels(depth);
    if (color) attach_colors(out.cloud, *color, in.width, in.height, color_name);
    out.objects = segment_objects(out.cloud.cloud, p);
    out.table_thinned = false;
    return std::move(out);
  };
  if (params.support == Support::kNone) return whole_frame(params);

  const PixelRays rays(in);
  const auto value_at = [&](int u, int v) {
    return depth.pixels[static_cast<std::size_t>(v) * in.width + u];
  };
  PointCloud grid;
  for (int v = 0; v < in.height; v += kFrameStride) {
    for (int u = 0; u < in.width; u += kFrameStride) {
      if (const std::uint16_t value = value_at(u, v)) {
        grid.points.push_back(PixelRays::at_depth(rays.ray(u, v), value * in.metres_per_unit));
      }
    }
  }
  PlaneResult plane;
  try {
    plane = fit_plane(grid, params.plane);
  } catch (const Error&) {
    // No table on the grid: the whole cloud decides (kAuto's flatness test, kTable's error).
    return whole_frame(params);
  }
  const TableBand band(grid, plane, params);
  // The band at every depth value the frame holds, once: a frame has a million pixels.
  std::vector<double> margin(static_cast<std::size_t>(highest - lowest) + 1);
  for (std::size_t k = 0; k < margin.size(); ++k) {
    margin[k] = band.margin_at_depth_m((lowest + static_cast<double>(k)) * in.metres_per_unit);
  }

  // The grid's pixels stay whatever they are, so the plane's inliers are the grid's; off the
  // grid, a pixel in the band is table and is left out, every other pixel is kept.
  TableCut cut;
  cut.margin_m = band.reference_margin_m();
  std::vector<std::size_t> grid_row;  // per grid point, its row in out.cloud
  grid_row.reserve(grid.size());
  PointCloud& cloud = out.cloud.cloud;
  // The signed distance of pixel (u, v) at depth z is z n . (x/z, y/z, 1) + d; for an
  // undistorted lens n . (x/z, y/z, 1) is a column's term plus a row's.
  const Vec3& n = plane.plane.normal;
  std::vector<double> column(rays.x_over_z().size()), row(rays.y_over_z().size());
  for (std::size_t u = 0; u < column.size(); ++u) column[u] = n.x() * rays.x_over_z()[u];
  for (std::size_t v = 0; v < row.size(); ++v) row[v] = n.y() * rays.y_over_z()[v] + n.z();
  for (int v = 0; v < in.height; ++v) {
    const bool grid_row_v = v % kFrameStride == 0;
    for (int u = 0; u < in.width; ++u) {
      const std::uint16_t value = value_at(u, v);
      if (value == 0) continue;
      const double z = value * in.metres_per_unit;
      const Eigen::Vector2d r = rays.ray(u, v);  // undistorted once, for the test and the point
      const double facing =
          rays.distorted() ? n.x() * r.x() + n.y() * r.y() + n.z() : column[u] + row[v];
      const double distance = z * facing + plane.plane.d_m;
      const double m = margin[value - lowest];
      const bool on_grid = grid_row_v && u % kFrameStride == 0;
      if (distance < -m) ++cut.behind;
      if (!on_grid && std::abs(distance) <= m) continue;
      if (on_grid) grid_row.push_back(cloud.size());
      if (distance > m) cut.above.push_back(cloud.size());
      cloud.points.push_back(PixelRays::at_depth(r, z));
      out.cloud.pixels.push_back(static_cast<std::uint32_t>(v * in.width + u));
    }
  }
  if (params.support == Support::kAuto && cut.behind > cut.above.size()) {
    return whole_frame(params);  // not a table (auto_scene's test): the whole cloud decides
  }
  for (std::size_t& i : plane.inliers) i = grid_row[i];
  cut.plane = std::move(plane);
  if (color) attach_colors(out.cloud, *color, in.width, in.height, color_name);
  const Scene scene = segment_scene(cloud, with_support(params, Support::kTable), &cut);
  out.objects = objects_of(cloud, scene, params, median_viewing_ray(grid));
  for (SegmentResult& object : out.objects) object.points.input = out.frame_points;
  out.table_thinned = true;
  return out;
}

}  // namespace fruitmesh
