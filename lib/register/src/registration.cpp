#include "fruitmesh/register/registration.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <nanoflann.hpp>
#include <numeric>
#include <random>
#include <string>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh {
namespace {

// nanoflann's dataset interface over a list of FPFH descriptors.
struct FpfhAdaptor {
  const std::vector<Fpfh>* features = nullptr;

  std::size_t kdtree_get_point_count() const { return features->size(); }
  float kdtree_get_pt(std::size_t index, std::size_t dim) const { return (*features)[index][dim]; }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox& /*unused*/) const {
    return false;
  }
};

using FpfhIndex =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, FpfhAdaptor, float>,
                                        FpfhAdaptor, static_cast<int>(kFpfhSize), std::size_t>;

// For every query descriptor, the index of its nearest descriptor in `index`.
std::vector<std::size_t> nearest_features(const FpfhIndex& index,
                                          const std::vector<Fpfh>& queries) {
  std::vector<std::size_t> out(queries.size(), 0);
  for (std::size_t i = 0; i < queries.size(); ++i) {
    float distance = 0.0F;
    index.knnSearch(queries[i].data(), 1, &out[i], &distance);
  }
  return out;
}

// Edge-length consistency of two pairs: rigid motion keeps the distance between them.
bool lengths_agree(double ds, double dt, double similarity) {
  return ds >= similarity * dt && dt >= similarity * ds;
}

std::size_t count_inliers(const std::vector<Vec3>& source, const std::vector<Vec3>& target,
                          const std::vector<Correspondence>& pairs, const Mat4& T,
                          double distance_sq) {
  std::size_t n = 0;
  for (const Correspondence& c : pairs) {
    if ((transform_point(T, source[c.source]) - target[c.target]).squaredNorm() <= distance_sq) ++n;
  }
  return n;
}

// The hypothesis refitted to its inlier pairs (eq. 15), when there are enough of them.
CoarseHypothesis refine(const std::vector<Vec3>& source, const std::vector<Vec3>& target,
                        const std::vector<Correspondence>& pairs, const Mat4& T,
                        double distance_sq) {
  std::vector<Vec3> s, t;
  for (const Correspondence& c : pairs) {
    if ((transform_point(T, source[c.source]) - target[c.target]).squaredNorm() <= distance_sq) {
      s.push_back(source[c.source]);
      t.push_back(target[c.target]);
    }
  }
  CoarseHypothesis h{T, s.size()};
  if (s.size() >= 3) {
    const Mat4 refitted = fit_rigid_transform(s, t);
    const std::size_t n = count_inliers(source, target, pairs, refitted, distance_sq);
    if (n >= h.inliers) h = {refitted, n};
  }
  return h;
}

// Adds a hypothesis to the best-first list unless a better one is already close to it.
void keep_best(std::vector<CoarseHypothesis>& kept, const CoarseHypothesis& h, std::size_t keep,
               double distance_m) {
  for (CoarseHypothesis& k : kept) {
    const Mat4 d = k.T_target_source.inverse() * h.T_target_source;
    const double angle = Eigen::AngleAxisd(Mat3(d.topLeftCorner<3, 3>())).angle();
    if (d.topRightCorner<3, 1>().norm() < distance_m && angle < 0.1) {
      if (h.inliers > k.inliers) k = h;
      std::stable_sort(kept.begin(), kept.end(),
                       [](const auto& a, const auto& b) { return a.inliers > b.inliers; });
      return;
    }
  }
  kept.push_back(h);
  std::stable_sort(kept.begin(), kept.end(),
                   [](const auto& a, const auto& b) { return a.inliers > b.inliers; });
  if (kept.size() > keep) kept.resize(keep);
}

void ransac(const std::vector<Vec3>& source, const std::vector<Vec3>& target,
            const std::vector<Correspondence>& pairs, const CoarseParams& p, CoarseResult& out) {
  std::mt19937_64 rng(p.seed);
  std::uniform_int_distribution<std::size_t> pick(0, pairs.size() - 1);
  const double distance_sq = p.inlier_distance_m * p.inlier_distance_m;
  std::vector<CoarseHypothesis> scored;
  for (int it = 0; it < p.max_iterations; ++it) {
    ++out.iterations;
    const std::array<Correspondence, 3> sample{pairs[pick(rng)], pairs[pick(rng)],
                                               pairs[pick(rng)]};
    bool ok = true;
    for (int a = 0; a < 3 && ok; ++a) {
      const Correspondence& ca = sample[static_cast<std::size_t>(a)];
      const Correspondence& cb = sample[static_cast<std::size_t>((a + 1) % 3)];
      const double ds = (source[ca.source] - source[cb.source]).norm();
      const double dt = (target[ca.target] - target[cb.target]).norm();
      ok = ds >= p.min_edge_m && lengths_agree(ds, dt, p.edge_similarity);
    }
    if (!ok) continue;
    const std::vector<Vec3> s{source[sample[0].source], source[sample[1].source],
                              source[sample[2].source]};
    const std::vector<Vec3> t{target[sample[0].target], target[sample[1].target],
                              target[sample[2].target]};
    const Mat4 T = fit_rigid_transform(s, t);
    const std::size_t n = count_inliers(source, target, pairs, T, distance_sq);
    if (n >= 3) keep_best(scored, {T, n}, p.keep, p.inlier_distance_m);
  }
  for (const CoarseHypothesis& h : scored) {
    keep_best(out.hypotheses, refine(source, target, pairs, h.T_target_source, distance_sq), p.keep,
              p.inlier_distance_m);
  }
}

// Greedy maximum cliques of the length-consistency graph, grown from the best-connected pairs.
void max_clique(const std::vector<Vec3>& source, const std::vector<Vec3>& target,
                const std::vector<Correspondence>& pairs, const CoarseParams& p,
                CoarseResult& out) {
  const std::size_t n = pairs.size();
  std::vector<std::vector<bool>> consistent(n, std::vector<bool>(n, false));
  std::vector<std::size_t> degree(n, 0);
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      const double ds = (source[pairs[a].source] - source[pairs[b].source]).norm();
      const double dt = (target[pairs[a].target] - target[pairs[b].target]).norm();
      if (std::fabs(ds - dt) <= p.inlier_distance_m && pairs[a].source != pairs[b].source &&
          pairs[a].target != pairs[b].target) {
        consistent[a][b] = consistent[b][a] = true;
        ++degree[a];
        ++degree[b];
      }
    }
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return degree[a] > degree[b]; });
  const double distance_sq = p.inlier_distance_m * p.inlier_distance_m;
  const std::size_t seeds = std::min(n, static_cast<std::size_t>(p.max_iterations));
  for (std::size_t s = 0; s < seeds; ++s) {
    ++out.iterations;
    std::vector<std::size_t> clique{order[s]};
    for (std::size_t c : order) {
      if (c == order[s] || !consistent[order[s]][c]) continue;
      if (std::all_of(clique.begin(), clique.end(),
                      [&](std::size_t m) { return consistent[m][c]; })) {
        clique.push_back(c);
      }
    }
    if (clique.size() < 3) continue;
    std::vector<Vec3> src, tgt;
    for (std::size_t c : clique) {
      src.push_back(source[pairs[c].source]);
      tgt.push_back(target[pairs[c].target]);
    }
    keep_best(out.hypotheses,
              refine(source, target, pairs, fit_rigid_transform(src, tgt), distance_sq), p.keep,
              p.inlier_distance_m);
  }
}

void check_icp(const KdTree& target, const std::vector<Vec3>& normals, const IcpParams& p) {
  if (target.empty()) throw Error("icp: the target has no points");
  if (p.method == IcpMethod::kPointToPlane && normals.size() != target.size()) {
    throw Error("icp: point-to-plane needs one normal per target point");
  }
  if (!(p.max_distance_m > 0.0) || !(p.min_distance_m > 0.0) || !(p.trim_sigma > 0.0) ||
      p.max_iterations < 1) {
    throw Error("icp: distances, trim_sigma and max_iterations must be positive");
  }
  if (p.planar_normal != Vec3::Zero() &&
      (p.method != IcpMethod::kPointToPlane || !(std::fabs(p.planar_normal.norm() - 1.0) < 1e-6))) {
    throw Error("icp: planar motion needs point-to-plane ICP and a unit normal");
  }
}

// The linearised point-to-plane step: the small motion (rotation vector, translation)
// minimising sum ((p + omega x p + t - q) . n)^2, applied as an exact rotation. With a planar
// normal u the motion is restricted to omega = theta u and t perpendicular to u: the normal
// equations are solved in that three-dimensional subspace.
Mat4 point_to_plane_step(const std::vector<Vec3>& p, const std::vector<Vec3>& q,
                         const std::vector<Vec3>& n, const std::vector<double>& w,
                         const Vec3& planar_normal) {
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    Eigen::Matrix<double, 6, 1> J;
    J << p[i].cross(n[i]), n[i];
    A += w[i] * J * J.transpose();
    b += w[i] * J * (q[i] - p[i]).dot(n[i]);
  }
  Eigen::Matrix<double, 6, 1> x;
  if (planar_normal == Vec3::Zero()) {
    x = A.ldlt().solve(b);
  } else {
    const Vec3 e1 = planar_normal.unitOrthogonal(), e2 = planar_normal.cross(e1);
    Eigen::Matrix<double, 6, 3> basis = Eigen::Matrix<double, 6, 3>::Zero();
    basis.block<3, 1>(0, 0) = planar_normal;
    basis.block<3, 1>(3, 1) = e1;
    basis.block<3, 1>(3, 2) = e2;
    x = basis * (basis.transpose() * A * basis).ldlt().solve(basis.transpose() * b);
  }
  Mat4 step = Mat4::Identity();
  const Vec3 omega = x.head<3>();
  if (omega.norm() > 0.0) {
    step.topLeftCorner<3, 3>() = Eigen::AngleAxisd(omega.norm(), omega.normalized()).matrix();
  }
  step.topRightCorner<3, 1>() = x.tail<3>();
  return step;
}

}  // namespace

Mat4 fit_rigid_transform(const std::vector<Vec3>& source, const std::vector<Vec3>& target,
                         const std::vector<double>& weights) {
  if (source.size() != target.size() || (!weights.empty() && weights.size() != source.size())) {
    throw Error("rigid fit: point sets and weights differ in size");
  }
  if (source.size() < 3) throw Error("rigid fit: needs at least 3 point pairs");
  double total = 0.0;
  Vec3 cs = Vec3::Zero(), ct = Vec3::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    total += w;
    cs += w * source[i];
    ct += w * target[i];
  }
  if (!(total > 0.0)) throw Error("rigid fit: the weights sum to zero");
  cs /= total;  // eq. 16
  ct /= total;
  Mat3 H = Mat3::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    H += w * (source[i] - cs) * (target[i] - ct).transpose();  // eq. 17's centred sets
  }
  const Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  const Mat3 R = svd.matrixV() * D * svd.matrixU().transpose();  // eq. 18
  Mat4 T = Mat4::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = ct - R * cs;  // eq. 19
  return T;
}

std::vector<Correspondence> mutual_matches(const std::vector<Fpfh>& source,
                                           const std::vector<Fpfh>& target) {
  std::vector<Correspondence> out;
  if (source.empty() || target.empty()) return out;
  const FpfhAdaptor sa{&source}, ta{&target};
  FpfhIndex source_index(static_cast<int>(kFpfhSize), sa,
                         nanoflann::KDTreeSingleIndexAdaptorParams(10));
  FpfhIndex target_index(static_cast<int>(kFpfhSize), ta,
                         nanoflann::KDTreeSingleIndexAdaptorParams(10));
  const std::vector<std::size_t> to_target = nearest_features(target_index, source);
  const std::vector<std::size_t> to_source = nearest_features(source_index, target);
  for (std::size_t i = 0; i < source.size(); ++i) {
    if (to_source[to_target[i]] == i) out.push_back({i, to_target[i]});
  }
  return out;
}

CoarseResult coarse_register(const std::vector<Vec3>& source, const std::vector<Vec3>& target,
                             const std::vector<Correspondence>& correspondences,
                             const CoarseParams& params) {
  for (const Correspondence& c : correspondences) {
    if (c.source >= source.size() || c.target >= target.size()) {
      throw Error("coarse registration: correspondence index out of range");
    }
  }
  CoarseResult out;
  out.correspondences = correspondences.size();
  if (correspondences.size() < 3) return out;
  if (params.method == CoarseMethod::kRansac) {
    ransac(source, target, correspondences, params, out);
  } else {
    max_clique(source, target, correspondences, params, out);
  }
  return out;
}

IcpResult icp(const std::vector<Vec3>& source, const KdTree& target,
              const std::vector<Vec3>& target_normals, const Mat4& initial,
              const IcpParams& params) {
  check_icp(target, target_normals, params);
  IcpResult out;
  out.T_target_source = initial;
  out.gate_m = params.max_distance_m;
  std::vector<Vec3> p, q, n;
  std::vector<double> w;
  for (int it = 0; it < params.max_iterations; ++it) {
    // Pairs: each mapped source point with its nearest target point inside the gate.
    p.clear();
    q.clear();
    n.clear();
    w.clear();
    double sum_sq = 0.0;       // of the residual minimised
    double distance_sq = 0.0;  // of the pair distances, which the gate compares
    const double gate_sq = out.gate_m * out.gate_m;
    for (const Vec3& s : source) {
      const Vec3 mapped = transform_point(out.T_target_source, s);
      Neighbor nearest;
      // The gate bounds the search itself: a point with no partner inside it costs little.
      if (!target.nearest_within(mapped, out.gate_m, nearest)) continue;
      distance_sq += nearest.squared_distance_m2;
      const double u = nearest.squared_distance_m2 / gate_sq;
      w.push_back((1.0 - u) * (1.0 - u));  // Tukey's biweight inside the gate
      p.push_back(params.method == IcpMethod::kPointToPoint ? s : mapped);
      q.push_back(target.points()[nearest.index]);
      if (params.method == IcpMethod::kPointToPlane) {
        n.push_back(target_normals[nearest.index]);
        const double along = (mapped - q.back()).dot(n.back());
        sum_sq += along * along;
      } else {
        sum_sq += nearest.squared_distance_m2;
      }
    }
    out.iterations = it + 1;
    out.inliers = p.size();
    out.fitness =
        source.empty() ? 0.0 : static_cast<double>(p.size()) / static_cast<double>(source.size());
    out.rmse_m = p.empty() ? 0.0 : std::sqrt(sum_sq / static_cast<double>(p.size()));
    if (p.size() < 6) break;  // too few pairs to constrain six degrees of freedom
    Mat4 step;
    if (params.method == IcpMethod::kPointToPoint) {
      const Mat4 next = fit_rigid_transform(p, q, w);  // eqs. 12-19 on the current pairs
      step = next * out.T_target_source.inverse();
      out.T_target_source = next;
    } else {
      step = point_to_plane_step(p, q, n, w, params.planar_normal);
      out.T_target_source = step * out.T_target_source;
    }
    // The gate follows the pair distances, not the point-to-plane residual: that one ignores
    // the sliding a wrong pose still has, and a gate under it would drop the pairs it needs.
    const double distance_rms = std::sqrt(distance_sq / static_cast<double>(p.size()));
    out.gate_m =
        std::clamp(params.trim_sigma * distance_rms, params.min_distance_m, params.max_distance_m);
    const double turn = Eigen::AngleAxisd(Mat3(step.topLeftCorner<3, 3>())).angle();
    if (step.topRightCorner<3, 1>().norm() < params.translation_tolerance_m &&
        turn < params.rotation_tolerance_rad) {
      out.converged = true;
      break;
    }
  }
  return out;
}

}  // namespace fruitmesh
