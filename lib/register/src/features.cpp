#include "fruitmesh/register/features.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh {
namespace {

void check_inputs(const KdTree& tree, const std::vector<Vec3>& normals, double radius_m) {
  if (normals.size() != tree.size()) {
    throw Error("descriptors: " + std::to_string(normals.size()) + " normals for " +
                std::to_string(tree.size()) + " points");
  }
  if (!(radius_m > 0.0) || !std::isfinite(radius_m)) {
    throw Error("descriptors: radius must be positive and finite");
  }
}

// PCL's binning: floor(bins * (f - lo) / (hi - lo)), clamped into range.
std::size_t bin_of(double value, double lo, double hi, std::size_t bins) {
  const double b = std::floor(static_cast<double>(bins) * (value - lo) / (hi - lo));
  return static_cast<std::size_t>(std::clamp(b, 0.0, static_cast<double>(bins - 1)));
}

using Spfh = std::array<float, kFpfhSize>;

// The simplified histogram of point i over its radius neighbours (which include i).
Spfh spfh_of(const std::vector<Vec3>& points, const std::vector<Vec3>& normals, std::size_t i,
             const std::vector<std::size_t>& neighbours) {
  Spfh h{};
  if (neighbours.size() < 2) return h;
  const float increment = 100.0F / static_cast<float>(neighbours.size() - 1);
  PairFeature f;
  for (std::size_t j : neighbours) {
    if (j == i || !pair_feature(points[i], normals[i], points[j], normals[j], f)) continue;
    h[bin_of(f.theta, -std::numbers::pi, std::numbers::pi, kFpfhBins)] += increment;
    h[kFpfhBins + bin_of(f.alpha, -1.0, 1.0, kFpfhBins)] += increment;
    h[2 * kFpfhBins + bin_of(f.phi, -1.0, 1.0, kFpfhBins)] += increment;
  }
  return h;
}

}  // namespace

std::vector<double> surface_variation(const KdTree& tree, std::size_t k) {
  if (tree.size() < 3 || k < 3) throw Error("curvature: needs at least 3 points and k >= 3");
  std::vector<double> out(tree.size(), 0.0);
  Neighbors nn;
  for (std::size_t i = 0; i < tree.size(); ++i) {
    tree.knn(tree.points()[i], k, nn);
    Vec3 mean = Vec3::Zero();
    for (std::size_t j : nn.indices) mean += tree.points()[j];
    mean /= static_cast<double>(nn.size());
    Mat3 cov = Mat3::Zero();  // eq. 1 (the 1/l factor cancels in the ratio)
    for (std::size_t j : nn.indices) {
      const Vec3 d = tree.points()[j] - mean;
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(cov, Eigen::EigenvaluesOnly);  // eq. 2
    const Vec3 lambda = eig.eigenvalues().cwiseMax(0.0);                         // increasing
    const double sum = lambda.sum();
    out[i] = sum > 0.0 ? lambda[0] / sum : 0.0;
  }
  return out;
}

bool pair_feature(const Vec3& p1, const Vec3& n1, const Vec3& p2, const Vec3& n2,
                  PairFeature& out) {
  out = PairFeature{};
  Vec3 d = p2 - p1;
  const double distance = d.norm();
  if (distance == 0.0) return false;
  // The source of the frame is the point whose normal is closer to the joining line.
  const double angle1 = n1.dot(d) / distance;
  const double angle2 = n2.dot(d) / distance;
  const Vec3* ns = &n1;
  const Vec3* nt = &n2;
  double phi = angle1;
  if (std::acos(std::fabs(angle1)) > std::acos(std::fabs(angle2))) {
    ns = &n2;
    nt = &n1;
    d = -d;
    phi = -angle2;
  }
  Vec3 v = d.cross(*ns);  // eq. 5 (PCL's sign: d x n_s rather than n_s x d)
  const double v_norm = v.norm();
  if (v_norm == 0.0) return false;
  v /= v_norm;
  const Vec3 w = ns->cross(v);                       // eq. 6
  out.alpha = v.dot(*nt);                            // eq. 7
  out.phi = phi;                                     // eq. 8, with u = n_s (eq. 4)
  out.theta = std::atan2(w.dot(*nt), ns->dot(*nt));  // eq. 9
  out.distance_m = distance;
  return true;
}

std::vector<Pfh> compute_pfh(const KdTree& tree, const std::vector<Vec3>& normals,
                             const FeatureParams& params) {
  check_inputs(tree, normals, params.radius_m);
  const std::vector<Vec3>& points = tree.points();
  std::vector<Pfh> out(points.size(), Pfh{});
  std::vector<std::size_t> nb;
  PairFeature f;
  for (std::size_t i = 0; i < points.size(); ++i) {
    nb = tree.radius(points[i], params.radius_m).indices;
    if (nb.size() < 2) continue;
    const float increment =
        100.0F / static_cast<float>(nb.size() * (nb.size() - 1) / 2);  // one per pair
    for (std::size_t a = 0; a < nb.size(); ++a) {
      for (std::size_t b = 0; b < a; ++b) {
        if (!pair_feature(points[nb[a]], normals[nb[a]], points[nb[b]], normals[nb[b]], f)) {
          continue;
        }
        const std::size_t index = bin_of(f.theta, -std::numbers::pi, std::numbers::pi, kPfhSplits) +
                                  kPfhSplits * bin_of(f.alpha, -1.0, 1.0, kPfhSplits) +
                                  kPfhSplits * kPfhSplits * bin_of(f.phi, -1.0, 1.0, kPfhSplits);
        out[i][index] += increment;
      }
    }
  }
  return out;
}

std::vector<Fpfh> compute_fpfh(const KdTree& tree, const std::vector<Vec3>& normals,
                               const FeatureParams& params) {
  check_inputs(tree, normals, params.radius_m);
  const std::vector<Vec3>& points = tree.points();
  const std::size_t n = points.size();
  std::vector<Neighbors> neighbourhoods(n);
  std::vector<Spfh> spfh(n);
  for (std::size_t i = 0; i < n; ++i) {
    neighbourhoods[i] = tree.radius(points[i], params.radius_m);
    spfh[i] = spfh_of(points, normals, i, neighbourhoods[i].indices);
  }
  std::vector<Fpfh> out(n, Fpfh{});
  for (std::size_t i = 0; i < n; ++i) {
    const Neighbors& nb = neighbourhoods[i];
    std::array<double, kFpfhSize> weighted{};
    for (std::size_t m = 0; m < nb.size(); ++m) {
      if (nb.squared_distances_m2[m] == 0.0) continue;         // the point itself (and duplicates)
      const double weight = 1.0 / nb.squared_distances_m2[m];  // eq. 10, PCL's 1 / d^2
      for (std::size_t b = 0; b < kFpfhSize; ++b) weighted[b] += weight * spfh[nb.indices[m]][b];
    }
    for (std::size_t block = 0; block < 3; ++block) {
      double sum = 0.0;
      for (std::size_t b = 0; b < kFpfhBins; ++b) sum += weighted[block * kFpfhBins + b];
      const double scale = sum > 0.0 ? 100.0 / sum : 0.0;
      for (std::size_t b = 0; b < kFpfhBins; ++b) {
        const std::size_t index = block * kFpfhBins + b;
        out[i][index] = static_cast<float>(weighted[index] * scale);
      }
    }
  }
  return out;
}

}  // namespace fruitmesh
