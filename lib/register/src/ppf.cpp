#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/register/registration.hpp"

namespace fruitmesh {
namespace {

// The rotation taking a unit normal to +x: the reference frame of a point pair (Drost, Sec. 3.3).
Mat3 to_x_axis(const Vec3& n) {
  return Eigen::Quaterniond::FromTwoVectors(n, Vec3::UnitX()).toRotationMatrix();
}

// The angle of a point about the x axis, after the reference point's frame is applied.
double angle_about_x(const Mat3& R, const Vec3& ref, const Vec3& p) {
  const Vec3 q = R * (p - ref);
  return std::atan2(q.z(), q.y());
}

// The bin of the angle whose cosine is c, among equal bins over [0, pi] whose inner edges have
// the (decreasing) cosines `edges`: the number of edges at or past the angle, which is
// floor(acos(c) / bin width) without the arc cosine (the key is computed for every pair).
std::size_t angle_bin(double c, const std::vector<double>& edges) {
  return static_cast<std::size_t>(
      std::partition_point(edges.begin(), edges.end(), [c](double e) { return e >= c; }) -
      edges.begin());
}

}  // namespace

PpfModel::PpfModel(std::vector<Vec3> points, std::vector<Vec3> normals, const PpfParams& params)
    : params_(params), points_(std::move(points)), normals_(std::move(normals)) {
  if (points_.size() != normals_.size()) throw Error("point-pair model: sizes differ");
  if (points_.size() < 2) throw Error("point-pair model: needs at least 2 points");
  if (!(params_.distance_step_m > 0.0) || params_.angle_bins < 2 || params_.reference_stride == 0) {
    throw Error("point-pair model: steps must be positive");
  }
  for (const Vec3& a : points_) {
    centre_ += a;
    for (const Vec3& b : points_) max_distance_m_ = std::max(max_distance_m_, (a - b).norm());
  }
  centre_ /= static_cast<double>(points_.size());
  const std::size_t half = static_cast<std::size_t>(params_.angle_bins / 2);
  // A key per distance bin and three angles' bins, each with an entry of the offsets table: a
  // template spans some ten steps (PpfParams), and one spanning thousands is no template.
  constexpr double kMaxKeys = 1 << 24;
  const double steps = max_distance_m_ / params_.distance_step_m;
  const double angle_keys =
      static_cast<double>(half) * static_cast<double>(half) * static_cast<double>(half);
  if (!((steps + 1.0) * angle_keys <= kMaxKeys)) {
    throw Error("point-pair model: the points span too many distance steps (" +
                std::to_string(steps) + ") for its key table");
  }
  distance_bins_ = static_cast<std::size_t>(steps) + 1;
  const double bins_per_radian = static_cast<double>(params_.angle_bins) / (2.0 * std::numbers::pi);
  for (std::size_t k = 1; k < half; ++k) {
    cos_edges_.push_back(
        std::cos(static_cast<double>(k) * std::numbers::pi / static_cast<double>(half)));
  }
  const std::size_t keys = distance_bins_ * half * half * half;
  // Counting sort of every ordered pair by key into a compressed row layout.
  std::vector<std::uint32_t> pair_key;
  std::vector<Entry> pair_entry;
  const std::size_t n = points_.size();
  pair_key.reserve(n * (n - 1));
  pair_entry.reserve(n * (n - 1));
  for (std::size_t i = 0; i < n; ++i) {
    const Mat3 R = to_x_axis(normals_[i]);
    for (std::size_t j = 0; j < n; ++j) {
      bool valid = false;
      const std::uint32_t k = key(points_[i], normals_[i], points_[j], normals_[j], valid);
      if (i == j || !valid) continue;
      pair_key.push_back(k);
      pair_entry.push_back(
          {static_cast<std::uint32_t>(i),
           static_cast<float>(angle_about_x(R, points_[i], points_[j]) * bins_per_radian)});
    }
  }
  offsets_.assign(keys + 1, 0);
  for (std::uint32_t k : pair_key) ++offsets_[k + 1];
  for (std::size_t k = 0; k < keys; ++k) offsets_[k + 1] += offsets_[k];
  entries_.resize(pair_entry.size());
  std::vector<std::uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
  for (std::size_t e = 0; e < pair_entry.size(); ++e) entries_[fill[pair_key[e]]++] = pair_entry[e];
}

std::uint32_t PpfModel::key(const Vec3& p1, const Vec3& n1, const Vec3& p2, const Vec3& n2,
                            bool& valid) const {
  const Vec3 d = p2 - p1;
  const double distance = d.norm();
  valid = distance > 0.0 && distance <= max_distance_m_;
  if (!valid) return 0;
  // Drost's feature (|d|, angle(n1, d), angle(n2, d), angle(n1, n2)), normals of unit length.
  const Vec3 u = d / distance;
  const std::size_t half = static_cast<std::size_t>(params_.angle_bins / 2);
  const std::size_t db =
      std::min(static_cast<std::size_t>(distance / params_.distance_step_m), distance_bins_ - 1);
  const std::size_t k =
      ((db * half + angle_bin(n1.dot(u), cos_edges_)) * half + angle_bin(n2.dot(u), cos_edges_)) *
          half +
      angle_bin(n1.dot(n2), cos_edges_);
  return static_cast<std::uint32_t>(k);
}

std::vector<CoarseHypothesis> PpfModel::vote(const std::vector<Vec3>& points,
                                             const std::vector<Vec3>& normals) const {
  return vote(KdTree(points), normals);
}

std::vector<CoarseHypothesis> PpfModel::vote(const KdTree& tree,
                                             const std::vector<Vec3>& normals) const {
  const std::vector<Vec3>& points = tree.points();
  if (points.size() != normals.size()) throw Error("point-pair voting: sizes differ");
  std::vector<CoarseHypothesis> poses;
  if (points.size() < 2) return poses;
  const auto bins = static_cast<std::size_t>(params_.angle_bins);
  const double bin_width = 2.0 * std::numbers::pi / static_cast<double>(bins);
  const double bins_per_radian = 1.0 / bin_width;
  const int wrap = params_.angle_bins;
  std::vector<std::uint32_t> votes(points_.size() * bins, 0);
  std::vector<std::size_t> partners;
  for (std::size_t r = 0; r < points.size(); r += params_.reference_stride) {
    std::fill(votes.begin(), votes.end(), 0U);
    const Mat3 R = to_x_axis(normals[r]);
    tree.radius_indices(points[r], max_distance_m_, partners);
    for (std::size_t j : partners) {
      bool valid = false;
      const std::uint32_t k = key(points[r], normals[r], points[j], normals[j], valid);
      if (j == r || !valid) continue;
      // The rotation angle theta = a_scene - alpha wrapped into [-pi, pi), binned as
      // (theta + pi) / bin_width: in bin units, a_scene + pi + bins (for a positive value, so
      // truncation is the floor) once per pair, minus the entry's alpha per entry. Both angles
      // lie in [-pi, pi], so the position lies in [bins / 2, 5 bins / 2]: one or two wraps.
      const double shifted =
          (angle_about_x(R, points[r], points[j]) + std::numbers::pi) * bins_per_radian + wrap;
      for (std::uint32_t e = offsets_[k]; e < offsets_[k + 1]; ++e) {
        int b = static_cast<int>(shifted - static_cast<double>(entries_[e].alpha_bins));
        b -= b >= 2 * wrap ? 2 * wrap : wrap;  // now in [-bins / 2, bins)
        if (b < 0) b += wrap;
        ++votes[entries_[e].point * bins + static_cast<std::size_t>(b)];
      }
    }
    const auto peak = std::max_element(votes.begin(), votes.end());
    if (*peak == 0) continue;
    const auto cell = static_cast<std::size_t>(peak - votes.begin());
    const std::size_t m = cell / bins;
    const double theta = -std::numbers::pi + (static_cast<double>(cell % bins) + 0.5) * bin_width;
    // T_scene_model = T_scene_g^-1 * Rx(theta) * T_model_g (both frames put the point at the
    // origin with its normal along +x).
    const Mat3 Rm = to_x_axis(normals_[m]);
    const Mat3 Rot = R.transpose() * Eigen::AngleAxisd(theta, Vec3::UnitX()).matrix() * Rm;
    CoarseHypothesis h;
    h.T_target_source.topLeftCorner<3, 3>() = Rot;
    h.T_target_source.topRightCorner<3, 1>() = points[r] - Rot * points_[m];
    h.inliers = *peak;
    poses.push_back(h);
  }
  // Pose clustering: greedy, most votes first; a cluster keeps its best pose, pools votes.
  std::stable_sort(poses.begin(), poses.end(),
                   [](const auto& a, const auto& b) { return a.inliers > b.inliers; });
  std::vector<CoarseHypothesis> clusters;
  for (const CoarseHypothesis& h : poses) {
    bool merged = false;
    for (CoarseHypothesis& c : clusters) {
      const Mat3 dR = c.T_target_source.topLeftCorner<3, 3>().transpose() *
                      h.T_target_source.topLeftCorner<3, 3>();
      const Vec3 centre_c = c.T_target_source.topLeftCorner<3, 3>() * centre_ +
                            c.T_target_source.topRightCorner<3, 1>();
      const Vec3 centre_h = h.T_target_source.topLeftCorner<3, 3>() * centre_ +
                            h.T_target_source.topRightCorner<3, 1>();
      const double dt = (centre_c - centre_h).norm();
      if (dt < params_.cluster_distance_m &&
          Eigen::AngleAxisd(dR).angle() < params_.cluster_angle_rad) {
        c.inliers += h.inliers;
        merged = true;
        break;
      }
    }
    if (!merged) clusters.push_back(h);
  }
  std::stable_sort(clusters.begin(), clusters.end(),
                   [](const auto& a, const auto& b) { return a.inliers > b.inliers; });
  if (clusters.size() > params_.keep) clusters.resize(params_.keep);
  return clusters;
}

}  // namespace fruitmesh
