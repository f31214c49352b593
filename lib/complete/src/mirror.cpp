#include "fruitmesh/complete/mirror.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "fruitmesh/core/error.hpp"
#include "resting_cloud.hpp"

namespace fruitmesh {
namespace {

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
  detail::check_resting_cloud(cloud, z_plane_m, 3, "mirror completion");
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
  detail::check_resting_cloud(cloud, z_plane_m, 3, "rim mirror completion");
  return mirror_about_rim(cloud, z_plane_m, fit_rim_plane(cloud, params));
}

MirrorResult mirror_complete(const FruitFrame& frame, const MirrorParams& params) {
  return mirror_complete(frame.cloud, frame.z_plane_m, params);
}

MirrorResult horizontal_mirror_complete(const PointCloud& cloud, double z_plane_m) {
  detail::check_resting_cloud(cloud, z_plane_m, 3, "horizontal mirror completion");
  double z_min = std::numeric_limits<double>::infinity();
  for (const Vec3& q : cloud.points) z_min = std::min(z_min, q.z());
  const double z_mirror = 0.5 * (z_min + z_plane_m);
  MirrorResult result = finish(cloud, Vec3(0.0, 0.0, z_mirror), Vec3::UnitZ());
  result.z_middle_m = z_mirror;
  result.gap_m = (2.0 * z_mirror - z_min) - z_plane_m;  // the mirrored top, zero up to rounding
  result.converged = true;
  return result;
}

namespace {

/// A depth camera loses a surface seen more obliquely than about 70-85 degrees (veil.hpp), so
/// the silhouette's rim is seen at least this far round: its half-width is at least
/// sin(kMinRimIncidenceDeg) of the widest ring's.
constexpr double kMinRimIncidenceDeg = 70.0;

/// The deepest the long axis can lie if the fruit's cross-sections are round: its top plus the
/// widest ring's largest possible half-width across the long axis, from the rim points (each
/// sector's outermost) along the silhouette's minor principal axis.
double round_section_depth(const PointCloud& cloud, const std::vector<Vec3>& rim, double z_min) {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const Vec3& p : cloud.points) centre += p.head<2>();
  centre /= static_cast<double>(cloud.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const Vec3& p : cloud.points) {
    const Eigen::Vector2d d = p.head<2>() - centre;
    scatter += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(scatter);
  const Eigen::Vector2d across = solver.eigenvectors().col(0);  // eigenvalues ascending
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec3& p : rim) {
    const double offset = (p.head<2>() - centre).dot(across);
    lo = std::min(lo, offset);
    hi = std::max(hi, offset);
  }
  return z_min + 0.5 * (hi - lo) / std::sin(kMinRimIncidenceDeg * std::numbers::pi / 180.0);
}

}  // namespace

double silhouette_widest_z(const PointCloud& cloud, const SilhouetteParams& params) {
  if (params.sectors < 3 || !(params.band_fraction > 0.0 && params.band_fraction <= 1.0) ||
      params.min_sector_points < 3) {
    throw Error(
        "silhouette completion: needs at least 3 sectors, a band fraction in (0, 1] and 3 "
        "points a sector");
  }
  if (cloud.size() < 3) throw Error("silhouette completion: fewer than 3 points");
  const auto sectors = static_cast<std::size_t>(params.sectors);
  // Each sector's rim: its outermost point.
  std::vector<double> rim_radius(sectors, -1.0);
  std::vector<Vec3> rim_point(sectors, Vec3::Zero());
  double z_min = std::numeric_limits<double>::infinity();
  for (const Vec3& p : cloud.points) {
    z_min = std::min(z_min, p.z());
    const std::size_t s = sector_of(p, params.sectors);
    const double rho = std::hypot(p.x(), p.y());
    if (rho > rim_radius[s]) {
      rim_radius[s] = rho;
      rim_point[s] = p;
    }
  }
  std::vector<double> rims;
  std::vector<Vec3> rim_points;
  for (std::size_t s = 0; s < sectors; ++s) {
    if (rim_radius[s] >= 0.0) {
      rims.push_back(rim_point[s].z());
      rim_points.push_back(rim_point[s]);
    }
  }
  std::nth_element(rims.begin(), rims.begin() + rims.size() / 2, rims.end());
  const double median_rim_z = rims[rims.size() / 2];
  const double band_top = median_rim_z - params.band_fraction * (median_rim_z - z_min);
  // Each sector's meridian is rho^2 = c0 + c2 (z - z0)^2, an ellipse with axes along rho and
  // z centred level with the widest ring at z0 (a circle when c2 = -1). The sectors keep
  // their own width c0 and curvature c2 but share z0, so every band point informs the one
  // depth that matters: for a given z0 each sector's fit is linear, and z0 minimises the
  // summed squared residual (a scan, then golden-section refinement).
  struct BandPoint {
    std::size_t sector;
    double rho2, z;
  };
  std::vector<BandPoint> band;
  std::vector<std::size_t> counts(sectors, 0);
  for (const Vec3& p : cloud.points) {
    if (p.z() < band_top) continue;
    const std::size_t s = sector_of(p, params.sectors);
    band.push_back({s, p.x() * p.x() + p.y() * p.y(), p.z()});
    ++counts[s];
  }
  std::size_t fitted_sectors = 0;
  for (std::size_t n : counts) fitted_sectors += n >= params.min_sector_points;
  if (fitted_sectors < 3) {
    throw Error("silhouette completion: fewer than 3 sectors of the rim hold a meridian arc (" +
                std::to_string(fitted_sectors) + ")");
  }
  // Residual of the per-sector linear fits rho^2 = c0 + c2 t, t = (z - z0)^2, for one z0.
  const auto residual = [&](double z0) {
    std::vector<std::array<double, 5>> sums(sectors, {0, 0, 0, 0, 0});  // n, t, t^2, r, r t
    for (const BandPoint& b : band) {
      if (counts[b.sector] < params.min_sector_points) continue;
      const double t = (b.z - z0) * (b.z - z0);
      auto& m = sums[b.sector];
      m[0] += 1;
      m[1] += t;
      m[2] += t * t;
      m[3] += b.rho2;
      m[4] += b.rho2 * t;
    }
    double total = 0;
    for (const BandPoint& b : band) {
      const auto& m = sums[b.sector];
      if (m[0] < 1) continue;
      const double det = m[0] * m[2] - m[1] * m[1];
      const double c2 = det > 0 ? (m[0] * m[4] - m[1] * m[3]) / det : 0.0;
      const double c0 = (m[3] - c2 * m[1]) / m[0];
      const double e = b.rho2 - c0 - c2 * (b.z - z0) * (b.z - z0);
      total += e * e;
    }
    return total;
  };
  // The widest ring lies between the fruit's top and one visible depth below its rim.
  const double depth = median_rim_z - z_min;
  double lo = z_min, hi = median_rim_z + depth;
  constexpr int kScanSteps = 64;  // a sixty-fourth of the range between scanned depths
  double best_z = lo, best = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= kScanSteps; ++k) {
    const double z = lo + (hi - lo) * k / kScanSteps;
    const double r = residual(z);
    if (r < best) {
      best = r;
      best_z = z;
    }
  }
  lo = best_z - (hi - z_min) / kScanSteps;
  hi = best_z + (hi - z_min) / kScanSteps;
  const double golden = (std::sqrt(5.0) - 1) / 2;
  double x1 = hi - golden * (hi - lo), x2 = lo + golden * (hi - lo);
  double f1 = residual(x1), f2 = residual(x2);
  constexpr double kDepthTolerance = 1e-12;  // [m] a thousandth of a micrometre
  while (hi - lo > kDepthTolerance * std::max(1.0, std::abs(best_z) / 1e-3)) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - golden * (hi - lo);
      f1 = residual(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + golden * (hi - lo);
      f2 = residual(x2);
    }
  }
  // The conic is exact on spheres and on ellipsoids with an axis along the view, but on a
  // strawberry's steep flanks it is ill-conditioned and can put the ring far too deep. Two
  // physical bounds hold it: the widest ring lies at or behind the visible rim, and no deeper
  // than a round cross-section would put it (docs/pipeline.md, "No table").
  return std::clamp(0.5 * (lo + hi), median_rim_z,
                    std::max(median_rim_z, round_section_depth(cloud, rim_points, z_min)));
}

MirrorResult silhouette_mirror_complete(const PointCloud& cloud, const SilhouetteParams& params) {
  const double z = silhouette_widest_z(cloud, params);
  MirrorResult result = finish(cloud, Vec3(0.0, 0.0, z), Vec3::UnitZ());
  result.plane = MirrorPlane::kSilhouette;
  result.z_middle_m = z;
  result.converged = true;
  return result;
}

}  // namespace fruitmesh
