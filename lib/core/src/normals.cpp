#include "fruitmesh/core/normals.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <string>
#include <tuple>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh {

namespace {

// Newton steps on the characteristic polynomial at most: from 0 the error falls as the square
// once the step is below the gap to the middle eigenvalue, so a well-separated plane converges
// in 3-4 steps; a repeated smallest eigenvalue converges only linearly, and its normal is
// undefined anyway.
constexpr int kMaxNewtonSteps = 16;

// A step below this fraction of the trace changes the root by less than its rounding.
constexpr double kNewtonRelStep = 1e-16;

// The middle eigenvalue must exceed this fraction of the largest for a neighbourhood to span
// a plane: below it the points lie on a line (or coincide) to rounding.
constexpr double kPlanarEigenvalueRatio = 1e-12;

void check_inputs(const KdTree& tree, std::size_t k, const char* what) {
  if (tree.size() < 3 || k < 3) {
    throw Error(std::string(what) + " needs at least 3 points and k >= 3, got " +
                std::to_string(tree.size()) + " points, k = " + std::to_string(k));
  }
}

void check_lists(const std::vector<Vec3>& points, const NeighborLists& lists, std::size_t k,
                 const char* what) {
  if (lists.size() != points.size() || k < 3) {
    throw Error(std::string(what) + " needs one neighbour row per point and k >= 3, got " +
                std::to_string(lists.size()) + " rows for " + std::to_string(points.size()) +
                " points, k = " + std::to_string(k));
  }
}

// Offsets from point i, summed in one pass: they are a few millimetres where the coordinates are
// tenths of a metre, so the scatter matrix, sum d d^T - count mean mean^T, loses only about
// eps r^2 / sigma^2 of itself to cancellation (r the neighbourhood's size, sigma its spread).
// The callers have checked k >= 3, one row per point and i in range.
LocalPlane plane_of(const std::vector<Vec3>& points, const NeighborLists& lists, std::size_t i,
                    std::size_t k) {
  const std::size_t begin = lists.row_begin(i);
  const std::size_t end = std::min(lists.row_end(i), begin + (k - 1));
  const Vec3& p = points[i];
  Vec3 sum = Vec3::Zero();
  ScatterSum products;
  for (std::size_t j = begin; j < end; ++j) {
    const Vec3 d = points[lists.indices[j]] - p;
    sum += d;
    products.add(d);
  }
  const double count = static_cast<double>(end - begin + 1);  // point i, at offset 0
  const Vec3 mean_offset = sum / count;
  // eq. 1: sum of (q - mean)(q - mean)^T = sum d d^T - count * mean mean^T
  Mat3 scatter = products.matrix();
  scatter.noalias() -= count * mean_offset * mean_offset.transpose();
  const SmallestEigenpair eigen = smallest_eigenpair(scatter);  // eq. 2
  LocalPlane plane;
  plane.mean = p + mean_offset;
  plane.normal = eigen.vector;
  plane.planar = eigen.middle > kPlanarEigenvalueRatio * eigen.largest &&
                 eigen.vector.squaredNorm() > 0 && eigen.vector.allFinite();
  return plane;
}

}  // namespace

LocalPlane fit_local_plane(const std::vector<Vec3>& points, const NeighborLists& lists,
                           std::size_t i, std::size_t k) {
  if (k < 3 || lists.size() != points.size() || i >= points.size()) {
    throw Error("plane fitting needs k >= 3, one neighbour row per point and a point in range");
  }
  return plane_of(points, lists, i, k);
}

std::vector<LocalPlane> fit_local_planes(const std::vector<Vec3>& points,
                                         const NeighborLists& lists, std::size_t k) {
  check_lists(points, lists, k, "plane fitting");
  std::vector<LocalPlane> planes(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) planes[i] = plane_of(points, lists, i, k);
  return planes;
}

std::vector<Vec3> project_onto_planes(const std::vector<Vec3>& points,
                                      const std::vector<LocalPlane>& planes) {
  if (planes.size() != points.size()) {
    throw Error("projection onto local planes needs one plane per point, got " +
                std::to_string(planes.size()) + " for " + std::to_string(points.size()));
  }
  std::vector<Vec3> projected(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const LocalPlane& plane = planes[i];
    const Vec3& p = points[i];
    projected[i] = plane.planar ? Vec3(p - (p - plane.mean).dot(plane.normal) * plane.normal) : p;
  }
  return projected;
}

SmallestEigenpair smallest_eigenpair(const Mat3& a) {
  SmallestEigenpair result;
  // The upper triangle, scaled to unit largest entry so that the cubic's coefficients neither
  // under- nor overflow.
  const double scale = std::max({std::abs(a(0, 0)), std::abs(a(0, 1)), std::abs(a(0, 2)),
                                 std::abs(a(1, 1)), std::abs(a(1, 2)), std::abs(a(2, 2))});
  if (!(scale > 0) || !std::isfinite(scale)) return result;
  const double inverse = 1.0 / scale;
  const double b00 = a(0, 0) * inverse, b01 = a(0, 1) * inverse, b02 = a(0, 2) * inverse;
  const double b11 = a(1, 1) * inverse, b12 = a(1, 2) * inverse, b22 = a(2, 2) * inverse;
  // det(b - x I) = -x^3 + c2 x^2 - c1 x + c0, with c1 the sum of the principal 2x2 minors.
  const double minor0 = b11 * b22 - b12 * b12, minor1 = b00 * b22 - b02 * b02,
               minor2 = b00 * b11 - b01 * b01;
  const double c2 = b00 + b11 + b22;
  const double c1 = minor0 + minor1 + minor2;
  const double c0 = b00 * minor0 - b01 * (b01 * b22 - b12 * b02) + b02 * (b01 * b12 - b11 * b02);
  // Newton from 0: the polynomial is positive and decreasing left of its smallest root and
  // convex there (its second derivative vanishes at c2 / 3, the mean eigenvalue), so the
  // iterates rise monotonically to the root. A step that stops rising is the root's rounding.
  double x = 0;
  for (int step = 0; step < kMaxNewtonSteps; ++step) {
    const double value = ((c2 - x) * x - c1) * x + c0;
    const double slope = (2 * c2 - 3 * x) * x - c1;
    if (!(slope < 0)) break;
    const double dx = -value / slope;
    if (!(dx > 0)) break;
    x += dx;
    if (dx <= kNewtonRelStep * c2) break;
  }
  // The other two from their sum and product: s = c2 - x, q = c1 - x s.
  const double sum = c2 - x, product = std::max(0.0, c1 - x * sum);
  const double largest = 0.5 * (sum + std::sqrt(std::max(0.0, sum * sum - 4 * product)));
  const double middle = largest > 0 ? product / largest : 0.0;
  result.smallest = x * scale;
  result.middle = middle * scale;
  result.largest = largest * scale;
  // The kernel of b - x I: the largest cross product of two of its rows.
  const Vec3 r0(b00 - x, b01, b02), r1(b01, b11 - x, b12), r2(b02, b12, b22 - x);
  const Vec3 c01 = r0.cross(r1), c02 = r0.cross(r2), c12 = r1.cross(r2);
  const double n01 = c01.squaredNorm(), n02 = c02.squaredNorm(), n12 = c12.squaredNorm();
  const Vec3& best = n01 >= n02 ? (n01 >= n12 ? c01 : c12) : (n02 >= n12 ? c02 : c12);
  const double norm = std::sqrt(std::max({n01, n02, n12}));
  if (norm > 0 && std::isfinite(norm)) result.vector = best / norm;
  return result;
}

std::vector<Vec3> estimate_normals(const std::vector<Vec3>& points, const NeighborLists& lists,
                                   const NormalParams& params) {
  check_lists(points, lists, params.k, "normal estimation");
  std::vector<Vec3> normals(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const LocalPlane plane = plane_of(points, lists, i, params.k);
    const Vec3 to_view = params.viewpoint - points[i];
    // A neighbourhood without a plane faces the viewer instead.
    const Vec3 n = plane.planar ? plane.normal : Vec3(to_view.normalized());
    normals[i] = n.dot(to_view) < 0 ? Vec3(-n) : n;
  }
  return normals;
}

std::vector<Vec3> smooth_to_local_planes(const std::vector<Vec3>& points,
                                         const NeighborLists& lists, std::size_t k) {
  check_lists(points, lists, k, "smoothing");
  return project_onto_planes(points, fit_local_planes(points, lists, k));
}

std::vector<Vec3> estimate_normals(const KdTree& tree, const NormalParams& params) {
  check_inputs(tree, params.k, "normal estimation");
  return estimate_normals(tree.points(), knn_lists(tree, params.k - 1), params);
}

std::vector<Vec3> smooth_to_local_planes(const KdTree& tree, std::size_t k) {
  check_inputs(tree, k, "smoothing");
  return smooth_to_local_planes(tree.points(), knn_lists(tree, k - 1), k);
}

std::vector<Vec3> outward_normals(const std::vector<Vec3>& points, std::size_t k) {
  if (k < 3) throw Error("outward_normals: k must be at least 3");
  if (points.size() < k) {
    throw Error("outward_normals: " + std::to_string(points.size()) +
                " points, fewer than k = " + std::to_string(k));
  }
  const NeighborLists lists = knn_lists(points, k - 1);  // throws for a non-finite coordinate
  const std::size_t n = points.size();
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& p : points) centroid += p;
  centroid /= static_cast<double>(n);
  std::vector<Vec3> normals(n);
  for (std::size_t i = 0; i < n; ++i) {
    const LocalPlane plane = fit_local_plane(points, lists, i, k);
    const Vec3 away = (points[i] - centroid).normalized();
    normals[i] = plane.planar                                   ? plane.normal
                 : away.allFinite() && away.squaredNorm() > 0.5 ? away
                                                                : Vec3::UnitZ();
  }
  // The k-nearest graph made symmetric: j is i's neighbour when either lists the other.
  std::vector<std::vector<std::size_t>> adjacent(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t r = lists.row_begin(i); r < lists.row_end(i); ++r) {
      const std::size_t j = lists.indices[r];
      adjacent[i].push_back(j);
      adjacent[j].push_back(i);
    }
  }
  // Prim's tree, grown from each component's farthest point in turn.
  std::vector<std::size_t> by_distance(n);
  for (std::size_t i = 0; i < n; ++i) by_distance[i] = i;
  std::sort(by_distance.begin(), by_distance.end(), [&](std::size_t a, std::size_t b) {
    return (points[a] - centroid).squaredNorm() > (points[b] - centroid).squaredNorm();
  });
  std::vector<bool> oriented(n, false);
  using Edge = std::tuple<double, std::size_t, std::size_t>;  // weight, parent, child
  std::priority_queue<Edge, std::vector<Edge>, std::greater<>> frontier;
  const auto reach = [&](std::size_t i) {
    oriented[i] = true;
    for (std::size_t j : adjacent[i]) {
      if (!oriented[j]) frontier.emplace(1.0 - std::abs(normals[i].dot(normals[j])), i, j);
    }
  };
  for (std::size_t root : by_distance) {
    if (oriented[root]) continue;
    if (normals[root].dot(points[root] - centroid) < 0) normals[root] = -normals[root];
    reach(root);
    while (!frontier.empty()) {
      const auto [weight, parent, child] = frontier.top();
      frontier.pop();
      if (oriented[child]) continue;
      if (normals[child].dot(normals[parent]) < 0) normals[child] = -normals[child];
      reach(child);
    }
  }
  double flux = 0;
  for (std::size_t i = 0; i < n; ++i) flux += normals[i].dot(points[i] - centroid);
  if (flux < 0) {
    for (Vec3& normal : normals) normal = -normal;
  }
  return normals;
}

}  // namespace fruitmesh
