#include "spin.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace fruitmesh::detail {
namespace {

/// Residuals beyond this many sigmas cost the same: a point that far is not this surface's
/// (the usual 3-sigma cut of a truncated quadratic).
constexpr double kTruncationSigmas = 3.0;
/// The curvature of the cost in the spin is fitted to spins of -2, -1, 0, 1 and 2 steps of
/// 3 degrees: inside the cost's basin (the search's spin step is 30 degrees), wide against
/// the dense samples' spacing (1% of the template's size) at the fruit's radius.
constexpr double kCurvatureStepDeg = 3.0;
constexpr int kCurvatureSteps = 2;
/// Rests screened in the coarse pass are at least this far apart (about 6 degrees), about the
/// spacing of a lying fruit's rests around its spin circle (docs/registration.md, step 10).
constexpr double kCoarseRestRad = 0.1;
/// The fine pass refines every rest this close to the best so far: three coarse spacings, so
/// rests a few coarse steps away on both sides are tried and can be reported as rivals.
constexpr double kFineRestRad = 0.3;
/// Screened poses refined: the best four at least kScreenApartDeg apart, so rivals a quarter
/// or half a turn away are refined too and can win or be reported.
constexpr std::size_t kRefined = 4;
/// A spin's basin in the cost is about this wide (the free spin's ICP returns from 30 degrees,
/// docs/registration.md): screened poses closer than this share one refinement.
constexpr double kScreenApartDeg = 30.0;
/// Two refined spins closer than this are one pose.
constexpr double kSamePoseDeg = 10.0;

double deg(double rad) { return rad * 180.0 / std::numbers::pi; }

/// T_camera_model turned by `angle` about the posed long axis through the posed centroid.
Mat4 spun(const Mat4& T_camera_model, const PoseTemplate& model, double angle) {
  Mat4 turn = Mat4::Identity();
  const Mat3 R = Eigen::AngleAxisd(angle, model.long_axis()).toRotationMatrix();
  turn.topLeftCorner<3, 3>() = R;
  turn.topRightCorner<3, 1>() = model.centroid() - R * model.centroid();
  return T_camera_model * turn;  // in model coordinates, about the model's own axis
}

/// The lowest posed surface sample's signed height above the table.
double clearance(const Mat4& T_camera_model, const SpinContext& ctx) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const Vec3& p : ctx.model.dense().points()) {
    lowest = std::min(lowest, ctx.table.signed_distance_m(transform_point(T_camera_model, p)));
  }
  return lowest;
}

/// The pose moved along the table normal until its clearance is `target`.
Mat4 seated(Mat4 T_camera_model, const SpinContext& ctx, double target) {
  const double lift = target - clearance(T_camera_model, ctx);
  T_camera_model.topRightCorner<3, 1>() += lift * ctx.table.normal;
  return T_camera_model;
}

/// The pose's cost in units of chi-square (sigma the scene's point noise), three physical terms
/// on one scale, every term truncated at kTruncationSigmas:
/// - each scene point: its squared distance to the posed surface, along the normal of the
///   nearest feature point (whose plane lies within a tenth of a millimetre of the surface at a
///   fruit's curvature, and whose tree is forty times smaller than the dense samples');
///   `points` may be a sample, each standing for point_weight;
/// - each camera-facing template sample the camera saw through (the observed depth along its
///   ray lies beyond it): the cost of the points_per_sample points it stands for, missing;
/// - each template sample inside the table: the same.
double spin_cost(const Mat4& T_camera_model, const std::vector<Vec3>& points, double point_weight,
                 double sigma, const SpinContext& ctx) {
  const PoseTemplate& model = ctx.model;
  const double cut = kTruncationSigmas * sigma;
  const double cap = kTruncationSigmas * kTruncationSigmas;
  const Mat4 T_model_camera = rigid_inverse(T_camera_model);
  double cost = 0.0;
  Neighbor nearest;
  for (const Vec3& q : points) {
    const Vec3 m = transform_point(T_model_camera, q);
    if (!model.coarse().nearest_within(m, cut + model.feature_spacing_m(), nearest)) {
      cost += cap;
      continue;
    }
    const Vec3& n = model.feature_normals()[nearest.index];
    const double r = n.dot(m - model.coarse().points()[nearest.index]) / sigma;
    cost += std::min(r * r, cap);
  }
  const Mat3 R = T_camera_model.topLeftCorner<3, 3>();
  std::size_t violations = 0;
  for (std::size_t i = 0; i < model.feature_points().size(); ++i) {
    const Vec3 q = transform_point(T_camera_model, model.feature_points()[i]);
    if (ctx.table.signed_distance_m(q) < -cut) {
      ++violations;
      continue;
    }
    if ((R * model.feature_normals()[i]).dot(-q) <= 0.0) continue;  // faces away
    const double z = ctx.grid.observed_z(q);
    if (z > 0.0 && z > q.z() + cut) ++violations;
  }
  return point_weight * cost + cap * ctx.points_per_sample * static_cast<double>(violations);
}

/// Robust sigma of the scene points' distances along the posed surface's normals: 1.4826 times
/// their median absolute value (a Gaussian's), never below half the dense sample spacing.
double residual_sigma(const Mat4& T_camera_model, const std::vector<Vec3>& points,
                      const PoseTemplate& model) {
  const Mat4 T_model_camera = rigid_inverse(T_camera_model);
  std::vector<double> r;
  r.reserve(points.size());
  Neighbor nearest;
  for (const Vec3& q : points) {
    const Vec3 m = transform_point(T_model_camera, q);
    if (!model.dense().nearest_within(m, model.radius_m(), nearest)) continue;
    r.push_back(std::fabs(
        model.dense_normals()[nearest.index].dot(m - model.dense().points()[nearest.index])));
  }
  const double floor = 0.5 * model.dense_spacing_m();
  if (r.empty()) return floor;
  std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2), r.end());
  return std::max(1.4826 * r[r.size() / 2], floor);
}

double turn_deg(const Mat4& a, const Mat4& b) {
  return deg(Eigen::AngleAxisd(Mat3(a.topLeftCorner<3, 3>().transpose() * b.topLeftCorner<3, 3>()))
                 .angle());
}

/// The found pose turned by the least rotation that puts the template's rest `k` down, then
/// about the table normal so its long axis lies along the found pose's (or the reverse, when
/// `reverse`), its centroid kept over the same spot of the table at the rest's height.
Mat4 rest_pose(const Mat4& T_found, std::size_t k, bool reverse, const SpinContext& ctx) {
  const PoseTemplate& model = ctx.model;
  const Vec3& rest = model.rest_directions()[k];
  const Vec3 up = ctx.table.normal;
  const Mat3 R = T_found.topLeftCorner<3, 3>();
  const Mat3 R0 = R * Eigen::Quaterniond::FromTwoVectors(rest, R.transpose() * -up).matrix();
  const Vec3 a = R0 * model.long_axis();
  const Vec3 found_axis = R * model.long_axis();
  const double yaw =
      std::atan2(up.dot(a.cross(found_axis)), a.dot(found_axis) - a.dot(up) * found_axis.dot(up)) +
      (reverse ? std::numbers::pi : 0.0);
  const Vec3 found_centre = transform_point(T_found, model.centroid());
  const Vec3 centre =
      found_centre + (model.rest_heights_m()[k] - ctx.table.signed_distance_m(found_centre)) * up;
  Mat4 T = Mat4::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(yaw, up).matrix() * R0;
  T.topRightCorner<3, 1>() = centre - T.topLeftCorner<3, 3>() * model.centroid();
  return T;
}

struct Spin {
  Mat4 T_camera_model;
  IcpResult fit;
  double cost = 0.0;
};

}  // namespace

bool same_pose(const PoseTemplate& model, const Mat4& a, const Mat4& b, double distance) {
  return (transform_point(a, model.centroid()) - transform_point(b, model.centroid())).norm() <
             distance &&
         turn_deg(a, b) < kSamePoseDeg;
}

SpinResult resolve_spin(const Mat4& T_camera_model, const std::vector<Vec3>& points,
                        const SpinContext& ctx) {
  const PoseTemplate& model = ctx.model;
  SpinResult out;
  out.T_camera_model = T_camera_model;
  out.clearance_m = clearance(T_camera_model, ctx);
  out.on_table = std::fabs(out.clearance_m) <= ctx.support_distance;
  if (points.size() < 6) return out;
  // Candidates are refined on a stride sample (ICP's basin does not need every point) and
  // compared on every point: the spin is the weakest angle, and ranking needs all the data.
  const std::size_t stride =
      (points.size() + ctx.params.max_icp_points - 1) / ctx.params.max_icp_points;
  std::vector<Vec3> sample;
  for (std::size_t i = 0; i < points.size(); i += stride) sample.push_back(points[i]);
  const double sample_weight =
      static_cast<double>(points.size()) / static_cast<double>(sample.size());
  const double sigma = residual_sigma(T_camera_model, sample, model);
  const bool on_table = out.on_table;
  const Vec3 up = ctx.table.normal;
  const auto cost = [&](const Mat4& T) { return spin_cost(T, points, 1.0, sigma, ctx); };
  // On the table the pose may slide and turn on it, not tip off its rest (planar ICP).
  const auto icp_on = [&](const std::vector<Vec3>& source, const Mat4& T, int iterations) {
    IcpParams params = ctx.icp;
    params.max_iterations = iterations;
    if (on_table) params.planar_normal = T.topLeftCorner<3, 3>().transpose() * up;
    return icp(source, model.dense(), model.dense_normals(), rigid_inverse(T), params);
  };
  std::vector<Spin> family;
  const auto refine = [&](const Mat4& T) {
    const IcpResult fit = icp_on(sample, T, ctx.params.verify_iterations);
    const Mat4 refined = rigid_inverse(fit.T_target_source);
    family.push_back({refined, fit, cost(refined)});
  };
  const auto cheapest = [&] {
    return std::min_element(family.begin(), family.end(),
                            [](const Spin& x, const Spin& y) { return x.cost < y.cost; })
        ->T_camera_model;
  };

  if (on_table) {
    // The template's rests, each turned about the table normal so the long axis lies along the
    // found pose's (or the reverse). Coarse to fine: rests kCoarseRestRad apart screened
    // unrefined on the sample, the kRefined best refined, then the rests near the best one
    // refined until the best stays where it is.
    const std::vector<Vec3>& rests = model.rest_directions();
    std::vector<std::pair<double, Mat4>> screened;
    std::vector<std::size_t> coarse;
    for (std::size_t i = 0; i < rests.size(); ++i) {
      if (std::any_of(coarse.begin(), coarse.end(), [&](std::size_t j) {
            return rests[j].dot(rests[i]) > std::cos(kCoarseRestRad);
          })) {
        continue;
      }
      coarse.push_back(i);
      for (bool reverse : {false, true}) {
        const Mat4 T = rest_pose(T_camera_model, i, reverse, ctx);
        screened.emplace_back(spin_cost(T, sample, sample_weight, sigma, ctx), T);
      }
    }
    std::sort(screened.begin(), screened.end(),
              [](const auto& x, const auto& y) { return x.first < y.first; });
    std::vector<Mat4> chosen;
    for (const auto& candidate : screened) {
      const Mat4& T = candidate.second;
      if (chosen.size() == kRefined) break;
      if (std::all_of(chosen.begin(), chosen.end(),
                      [&](const Mat4& c) { return turn_deg(c, T) >= kScreenApartDeg; })) {
        chosen.push_back(T);
        refine(T);
      }
    }
    std::vector<bool> tried(rests.size(), false);
    for (Mat4 best = family.empty() ? T_camera_model : cheapest(); !family.empty();) {
      const Vec3 best_down = best.topLeftCorner<3, 3>().transpose() * -up;
      for (std::size_t i = 0; i < rests.size(); ++i) {
        if (!tried[i] && rests[i].dot(best_down) > std::cos(kFineRestRad)) {
          tried[i] = true;
          refine(rest_pose(best, i, false, ctx));
        }
      }
      const Mat4 next = cheapest();
      if (next == best) break;
      best = next;
    }
  } else {
    // Off the table (on other fruit): every spin step about the long axis, free ICP.
    for (int k = 0; k < ctx.params.spin_steps; ++k) {
      refine(spun(T_camera_model, model, 2.0 * std::numbers::pi * k / ctx.params.spin_steps));
    }
  }

  if (family.empty()) return out;
  std::sort(family.begin(), family.end(),
            [](const Spin& a, const Spin& b) { return a.cost < b.cost; });
  std::vector<Spin> distinct;
  for (const Spin& s : family) {
    if (std::none_of(distinct.begin(), distinct.end(), [&](const Spin& d) {
          return same_pose(model, d.T_camera_model, s.T_camera_model, ctx.icp.min_distance_m);
        })) {
      distinct.push_back(s);
    }
  }
  // The winner polished on every point.
  Spin& best = distinct.front();
  best.fit = icp_on(points, best.T_camera_model, ctx.params.polish_iterations);
  best.T_camera_model = rigid_inverse(best.fit.T_target_source);
  best.cost = cost(best.T_camera_model);

  // Posterior weights: exp(-cost / (2 inflation^2)), normalised over the distinct poses.
  const double scale = 2.0 * ctx.params.residual_inflation * ctx.params.residual_inflation;
  double total = 0.0;
  std::vector<double> weight;
  for (const Spin& s : distinct) {
    weight.push_back(std::exp(-std::max(0.0, s.cost - best.cost) / scale));
    total += weight.back();
  }
  out.T_camera_model = best.T_camera_model;
  out.fit = best.fit;
  out.weight = weight.front() / total;
  for (std::size_t i = 1; i < distinct.size(); ++i) {
    if (weight[i] / total >= ctx.params.min_alternative_weight) {
      out.alternatives.push_back({distinct[i].T_camera_model, weight[i] / total});
    }
  }
  out.clearance_m = clearance(best.T_camera_model, ctx);
  out.on_table = std::fabs(out.clearance_m) <= ctx.support_distance;

  // The spin's standard deviation from the cost's curvature: with cost = chi-square times
  // inflation^2, the Fisher information in the angle is half the chi-square's second
  // derivative c'', so sigma = inflation sqrt(2 / c''). c'' is twice the quadratic
  // coefficient of a least-squares parabola through the cost at kCurvatureSteps spins about
  // the long axis, which smooths the steps of the truncated and counted terms.
  const double step = kCurvatureStepDeg * std::numbers::pi / 180.0;
  double mean_square = 0.0;
  for (int k = -kCurvatureSteps; k <= kCurvatureSteps; ++k) mean_square += k * k;
  mean_square /= 2 * kCurvatureSteps + 1;
  double numerator = 0.0, denominator = 0.0;
  for (int k = -kCurvatureSteps; k <= kCurvatureSteps; ++k) {
    Mat4 T = spun(best.T_camera_model, model, k * step);
    if (on_table) T = seated(T, ctx, out.clearance_m);
    const double u = (k * k - mean_square) * step * step;
    numerator += u * cost(T);
    denominator += u * u;
  }
  const double second_derivative = 2.0 * numerator / denominator;
  if (second_derivative > 0.0) {
    out.sigma_deg = std::min(180.0, deg(std::sqrt(scale / second_derivative)));
  }
  return out;
}

}  // namespace fruitmesh::detail
