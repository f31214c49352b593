#include "fruitmesh/complete/mirror.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh {
namespace {

void check_cloud(const PointCloud& cloud, double z_plane_m, const char* who) {
  cloud.check_consistent();
  if (cloud.size() < 3) {
    throw Error(std::string(who) + ": need at least 3 points, got " + std::to_string(cloud.size()));
  }
  double z_min = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite()) {
      throw Error(std::string(who) + ": point " + std::to_string(i) +
                  " has a NaN or infinite coordinate");
    }
    z_min = std::min(z_min, cloud.points[i].z());
  }
  if (!std::isfinite(z_plane_m) || !(z_plane_m > z_min)) {
    throw Error(std::string(who) + ": the placement plane z = " + std::to_string(z_plane_m) +
                " m is not below the fruit (its top is at z = " + std::to_string(z_min) + " m)");
  }
}

// The input followed by its reflection about the plane through `point` with unit normal
// `normal`: p' = p - 2 ((p - point) . normal) normal; normals reflected, colours repeated.
MirrorResult finish(const PointCloud& in, const Vec3& point, const Vec3& normal) {
  MirrorResult result;
  result.completed = in;
  result.original_points = in.size();
  result.plane_point = point;
  result.plane_normal = normal;
  PointCloud& out = result.completed;
  for (const Vec3& p : in.points) out.points.push_back(p - 2.0 * (p - point).dot(normal) * normal);
  for (const Vec3& n : in.normals) out.normals.push_back(n - 2.0 * n.dot(normal) * normal);
  out.colors.insert(out.colors.end(), in.colors.begin(), in.colors.end());
  return result;
}

// The mirrored cloud's contact depth: the given quantile of its z values (quantile 1: the
// largest, as the paper has it).
double contact_z(const std::vector<Vec3>& points, const Vec3& point, const Vec3& normal,
                 double quantile) {
  std::vector<double> z;
  z.reserve(points.size());
  for (const Vec3& p : points) z.push_back(p.z() - 2.0 * (p - point).dot(normal) * normal.z());
  const auto rank =
      static_cast<std::ptrdiff_t>(std::floor(quantile * static_cast<double>(z.size() - 1)));
  if (rank + 1 == static_cast<std::ptrdiff_t>(z.size()))
    return *std::max_element(z.begin(), z.end());
  std::nth_element(z.begin(), z.begin() + rank, z.end());
  return z[static_cast<std::size_t>(rank)];
}

std::size_t sector_of(const Vec3& p, int sectors) {
  const double turn = (std::atan2(p.y(), p.x()) + std::numbers::pi) / (2.0 * std::numbers::pi);
  return std::min(static_cast<std::size_t>(turn * sectors), static_cast<std::size_t>(sectors - 1));
}

// Least squares over three unknowns by their normal equations: add (row, value) pairs, then
// solve; a non-finite solution means the rows do not span the three unknowns.
class LeastSquares3 {
 public:
  void add(const Vec3& row, double value) {
    normal_matrix_ += row * row.transpose();
    rhs_ += row * value;
  }
  Vec3 solve() const { return normal_matrix_.ldlt().solve(rhs_); }

 private:
  Mat3 normal_matrix_ = Mat3::Zero();
  Vec3 rhs_ = Vec3::Zero();
};

// The mirror about the rim plane lowered to the widest ring, images below the table clamped
// onto it (rim_mirror_complete, once the rim is known).
MirrorResult mirror_about_rim(const PointCloud& cloud, double z_plane_m, const RimPlane& rim) {
  // z - b x - c y = a + drop has the normal (-b, -c, 1).
  const double a = rim.widest_z_at_origin();
  MirrorResult result = finish(cloud, Vec3(0.0, 0.0, a), Vec3(-rim.b, -rim.c, 1.0).normalized());
  for (std::size_t i = result.original_points; i < result.completed.size(); ++i) {
    double& z = result.completed.points[i].z();
    if (z > z_plane_m) {
      z = z_plane_m;
      ++result.clamped_points;
    }
  }
  result.plane = MirrorPlane::kRim;
  result.z_middle_m = a;
  result.gap_m = 0.0;
  result.converged = true;
  return result;
}

}  // namespace

MirrorResult mirror_complete(const PointCloud& cloud, double z_plane_m,
                             const MirrorParams& params) {
  if (!(params.tolerance_m > 0.0) || params.max_iterations < 1 ||
      !(params.contact_quantile > 0.0 && params.contact_quantile <= 1.0)) {
    throw Error(
        "mirror completion: tolerance and iteration cap must be positive, the contact "
        "quantile in (0, 1]");
  }
  check_cloud(cloud, z_plane_m, "mirror completion");
  const std::vector<Vec3>& p = cloud.points;
  const auto lowest_y = std::min_element(
      p.begin(), p.end(), [](const Vec3& a, const Vec3& b) { return a.y() < b.y(); });
  const Vec3 p1 = *lowest_y;  // Point 1: the tip after the flip rule
  double y_max = p1.y(), z_min = p1.z();
  for (const Vec3& q : p) {
    y_max = std::max(y_max, q.y());
    z_min = std::min(z_min, q.z());
  }
  const double dy = y_max - p1.y();
  if (!(dy > 0.0)) throw Error("mirror completion: the cloud has no extent along y");

  // The plane through P1, P2 = (x_min, y_max, z_mid), P3 = (x_max, y_max, z_mid) contains
  // P3 - P2 = (x_max - x_min) e_x and P2 - P1; its normal is e_x x (0, dy, z_mid - P1.z),
  // written out so that it stays defined when x_max = x_min.
  const auto normal_for = [&](double z_mid) {
    return Vec3(0.0, -(z_mid - p1.z()), dy).normalized();
  };
  double z_upper = z_plane_m, z_lower = z_min;
  double z_mid = 0.0, gap = 0.0;
  int iterations = 0;
  bool converged = false;
  for (int step = 1; step <= params.max_iterations; ++step) {
    iterations = step;
    z_mid = 0.5 * (z_upper + z_lower);  // eq. 9
    gap = contact_z(p, p1, normal_for(z_mid), params.contact_quantile) - z_plane_m;
    if (std::abs(gap) < params.tolerance_m) {
      converged = true;
      break;
    }
    if (gap > 0.0) {
      z_upper = z_mid;  // the mirror passes through the placement plane
    } else {
      z_lower = z_mid;
    }
  }
  const Vec3 normal = normal_for(z_mid);
  if (params.standing_rule) {
    // The paper's plane at the centroid (x = y = 0): n . ((0, 0, z) - P1) = 0 with n.x = 0.
    const double z_paper = p1.z() + normal.y() * p1.y() / normal.z();
    const RimPlane rim = fit_rim_plane(cloud, params.rim);
    if (rim.a > z_paper) return mirror_about_rim(cloud, z_plane_m, rim);
  }
  MirrorResult result = finish(cloud, p1, normal);
  result.z_middle_m = z_mid;
  result.gap_m = gap;
  result.iterations = iterations;
  result.converged = converged;
  return result;
}

RimPlane fit_rim_plane(const PointCloud& cloud, const RimParams& params) {
  const int sectors = params.sectors;
  if (sectors < 3) throw Error("rim plane: needs at least 3 sectors");
  if (!(params.band_fraction > 0.0 && params.band_fraction <= 1.0) ||
      !(params.max_meridian_radius > 0.0)) {
    throw Error(
        "rim plane: the profile band fraction must lie in (0, 1] and the meridian radius "
        "ratio be positive");
  }
  // The farthest point from the vertical axis in each sector of the azimuth about the origin.
  std::vector<double> best_radius(static_cast<std::size_t>(sectors), -1.0);
  std::vector<std::size_t> best_index(static_cast<std::size_t>(sectors), 0);
  std::vector<std::size_t> sector(cloud.size());
  double z_min = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Vec3& p = cloud.points[i];
    z_min = std::min(z_min, p.z());
    const double radius = std::hypot(p.x(), p.y());
    sector[i] = sector_of(p, sectors);
    if (radius > best_radius[sector[i]]) {
      best_radius[sector[i]] = radius;
      best_index[sector[i]] = i;
    }
  }
  RimPlane plane;
  for (std::size_t s = 0; s < best_radius.size(); ++s) {
    if (best_radius[s] >= 0.0) plane.rim.push_back(cloud.points[best_index[s]]);
  }
  if (plane.rim.size() < 3) {
    throw Error("rim plane: the cloud's silhouette fills fewer than 3 sectors");
  }
  // Least squares z = a + b x + c y.
  LeastSquares3 plane_fit;
  for (const Vec3& p : plane.rim) plane_fit.add(Vec3(1.0, p.x(), p.y()), p.z());
  const Vec3 abc = plane_fit.solve();
  if (!abc.allFinite()) throw Error("rim plane: the rim points are collinear");
  plane.a = abc(0);
  plane.b = abc(1);
  plane.c = abc(2);
  double sum_sq = 0.0;
  for (const Vec3& p : plane.rim) {
    const double r = p.z() - plane.z_at(p.x(), p.y());
    sum_sq += r * r;
  }
  plane.rms_m = std::sqrt(sum_sq / static_cast<double>(plane.rim.size()));

  // Where the profile is widest. Near its widest ring a smooth body's meridian is a circle of
  // some radius rho, centred widest_drop below the observed rim (grazing views lose the
  // steepest band): a point u above the rim is narrower than the rim by
  // d(u) = ((u + drop)^2 - drop^2) / (2 rho) = (drop / rho) u + u^2 / (2 rho),
  // so a fit d = d0 + alpha u + beta u^2 over the band above the rim gives
  // drop = alpha / (2 beta); the constant d0 absorbs the rim radius's own noise (each
  // sector's rim is its outermost, so noisiest, point).
  const double band_m = params.band_fraction * std::max(0.0, plane.a - z_min);
  LeastSquares3 profile_fit;
  std::size_t band_points = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Vec3& p = cloud.points[i];
    const double u = plane.z_at(p.x(), p.y()) - p.z();
    if (u < 0.0 || u > band_m) continue;
    profile_fit.add(Vec3(1.0, u, u * u), best_radius[sector[i]] - std::hypot(p.x(), p.y()));
    ++band_points;
  }
  // A meridian flatter than max_meridian_radius rim radii is taken as straight (a cone), so
  // nothing says the profile turns; without this, beta -> 0 sends the drop to infinity.
  double rim_radius = 0.0;
  for (const double r : best_radius) rim_radius += std::max(r, 0.0);
  rim_radius /= static_cast<double>(plane.rim.size());
  const double min_beta = 1.0 / (2.0 * params.max_meridian_radius * rim_radius);
  if (band_points >= params.min_band_points) {
    const Vec3 profile = profile_fit.solve();
    const double alpha = profile(1), beta = profile(2);
    if (profile.allFinite() && alpha > 0.0 && beta > min_beta) {
      plane.widest_drop_m = std::min(alpha / (2.0 * beta), band_m);
    }
  }
  return plane;
}

MirrorResult rim_mirror_complete(const PointCloud& cloud, double z_plane_m,
                                 const RimParams& params) {
  check_cloud(cloud, z_plane_m, "rim mirror completion");
  return mirror_about_rim(cloud, z_plane_m, fit_rim_plane(cloud, params));
}

MirrorResult mirror_complete(const FruitFrame& frame, const MirrorParams& params) {
  return mirror_complete(frame.cloud, frame.z_plane_m, params);
}

MirrorResult horizontal_mirror_complete(const PointCloud& cloud, double z_plane_m) {
  check_cloud(cloud, z_plane_m, "horizontal mirror completion");
  double z_min = std::numeric_limits<double>::infinity();
  for (const Vec3& q : cloud.points) z_min = std::min(z_min, q.z());
  const double z_mirror = 0.5 * (z_min + z_plane_m);
  MirrorResult result = finish(cloud, Vec3(0.0, 0.0, z_mirror), Vec3::UnitZ());
  result.z_middle_m = z_mirror;
  result.gap_m = (2.0 * z_mirror - z_min) - z_plane_m;  // the mirrored top, zero up to rounding
  result.converged = true;
  return result;
}

}  // namespace fruitmesh
