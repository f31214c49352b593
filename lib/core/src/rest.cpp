#include "fruitmesh/core/rest.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh {
namespace {

/// The support point along `down` and h there.
double support(const std::vector<Vec3>& surface, const Vec3& centroid, const Vec3& down,
               Vec3& point) {
  double best = -std::numeric_limits<double>::infinity();
  for (const Vec3& p : surface) {
    const double h = (p - centroid).dot(down);
    if (h > best) {
      best = h;
      point = p;
    }
  }
  return best;
}

/// The first step of a descent, radians: about 3 degrees, a tenth of a typical basin.
constexpr double kFirstStepRad = 0.05;
/// Descents stop after this many steps (each halving or doubling counts): far more than a
/// descent from anywhere on the sphere to a tolerance of 1e-5 needs.
constexpr int kMaxSteps = 400;
/// roll_to_rest first descends among the points that can be the support within this turn of
/// the start (0.05 rad, about 3 degrees: a rest found on a coarser sample of the surface is
/// nearer than that to the surface's own).
constexpr double kLocalTurnRad = 0.05;

/// Steepest descent of h from `down` (unit) on `surface`, as roll_to_rest describes. With a
/// cone (unit axis and cosine of its half-angle), a step that would leave it ends the descent
/// and sets `left`.
Vec3 descend(const std::vector<Vec3>& surface, const Vec3& centroid, Vec3 down,
             double tolerance_rad, const Vec3& cone_axis = Vec3::Zero(), double cone_cos = -2.0,
             bool* left = nullptr) {
  Vec3 point = Vec3::Zero();
  double height = support(surface, centroid, down, point);
  double step = kFirstStepRad;
  for (int k = 0; k < kMaxSteps && step > tolerance_rad; ++k) {
    const Vec3 lever = point - centroid;
    const Vec3 gradient = lever - lever.dot(down) * down;  // h's gradient on the sphere
    if (!(gradient.norm() > 0.0)) break;                   // the centroid is above the contact
    const Vec3 trial =
        (std::cos(step) * down - std::sin(step) * gradient.normalized()).normalized();
    if (trial.dot(cone_axis) < cone_cos) {
      *left = true;
      break;
    }
    Vec3 trial_point = Vec3::Zero();
    const double trial_height = support(surface, centroid, trial, trial_point);
    if (trial_height < height) {
      down = trial;
      point = trial_point;
      height = trial_height;
      step *= 2.0;
    } else {
      step *= 0.5;
    }
  }
  return down;
}

}  // namespace

double rest_height(const std::vector<Vec3>& surface, const Vec3& centroid, const Vec3& down) {
  if (surface.empty()) throw Error("rest: the body has no surface points");
  Vec3 point = Vec3::Zero();
  return support(surface, centroid, down.normalized(), point);
}

Vec3 roll_to_rest(const std::vector<Vec3>& surface, const Vec3& centroid, Vec3 down,
                  double tolerance_rad) {
  if (surface.empty()) throw Error("rest: the body has no surface points");
  if (!(down.norm() > 0.0)) throw Error("rest: the down direction is zero");
  down.normalize();
  // Turning `down` by an angle a changes any point's height by at most its distance from the
  // centroid times 2 sin(a / 2), so within kLocalTurnRad of the start the support point is one
  // of the points within twice that (for the reach) of the start's support plane: descend on
  // those first, and on every point only when the descent would leave that cone.
  double reach = 0.0;
  for (const Vec3& p : surface) reach = std::max(reach, (p - centroid).norm());
  Vec3 point = Vec3::Zero();
  const double start_height = support(surface, centroid, down, point);
  const double margin = 4.0 * reach * std::sin(0.5 * kLocalTurnRad);
  std::vector<Vec3> near_support;
  for (const Vec3& p : surface) {
    if ((p - centroid).dot(down) >= start_height - margin) near_support.push_back(p);
  }
  bool left = false;
  const Vec3 local =
      descend(near_support, centroid, down, tolerance_rad, down, std::cos(kLocalTurnRad), &left);
  return left ? descend(surface, centroid, local, tolerance_rad) : local;
}

std::vector<Vec3> rest_directions(const std::vector<Vec3>& surface, const Vec3& centroid,
                                  int starts, double merge_rad) {
  if (starts < 1) throw Error("rest: needs at least one start");
  std::vector<std::pair<double, Vec3>> rests;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < starts; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / starts;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const Vec3 start(r * std::cos(golden * i), r * std::sin(golden * i), z);
    const Vec3 d = roll_to_rest(surface, centroid, start);
    rests.emplace_back(rest_height(surface, centroid, d), d);
  }
  std::sort(rests.begin(), rests.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Vec3> out;
  for (const auto& rest : rests) {
    const Vec3& d = rest.second;
    const bool seen = std::any_of(out.begin(), out.end(), [&](const Vec3& e) {
      return std::acos(std::clamp(e.dot(d), -1.0, 1.0)) < merge_rad;
    });
    if (!seen) out.push_back(d);
  }
  return out;
}

}  // namespace fruitmesh
