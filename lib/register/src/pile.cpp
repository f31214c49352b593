#include "fruitmesh/register/pile.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <memory>
#include <string>

#include "depth_grid.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/normals.hpp"
#include "fruitmesh/core/stopwatch.hpp"
#include "fruitmesh/segment/clusters.hpp"
#include "fruitmesh/segment/segment.hpp"
#include "pick_order.hpp"
#include "spin.hpp"
#include "voxels.hpp"

namespace fruitmesh {
namespace {

using detail::assign_pick_order;
using detail::DepthGrid;
using detail::occupied_voxels;
using detail::voxelize;
using detail::Voxelized;

// The median camera depth of the points (0 for none): the scale of angular grid cells.
double median_depth(const std::vector<Vec3>& points) {
  if (points.empty()) return 0.0;
  std::vector<double> z;
  z.reserve(points.size());
  for (const Vec3& q : points) z.push_back(q.z());
  std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
  return z[z.size() / 2];
}

// Descriptors of a scene point set: voxel-averaged, normals toward the camera, FPFH.
struct SceneFeatures {
  std::vector<Vec3> points;
  std::vector<Vec3> normals;  // toward the camera
  std::vector<Fpfh> fpfh;     // empty for point-pair voting
  KdTree tree{{}};            // over `points`, for voting and verification
};

SceneFeatures scene_features(const std::vector<Vec3>& points, const PoseTemplate& model,
                             bool fpfh) {
  SceneFeatures out;
  out.points = voxelize(points, nullptr, model.feature_spacing_m()).points;
  if (out.points.size() < std::max<std::size_t>(model.params().normal_k, 3)) return out;
  KdTree tree(out.points);
  NormalParams normal_params;
  normal_params.k = model.params().normal_k;
  out.normals = estimate_normals(tree, normal_params);  // eqs. 1-2
  if (fpfh) {
    FeatureParams fp;
    fp.radius_m = model.params().fpfh_radius_factor * model.feature_spacing_m();
    out.fpfh = compute_fpfh(tree, out.normals, fp);
    out.tree = std::move(tree);
  } else {
    Voxelized coarse = voxelize(out.points, &out.normals, model.pair_spacing_m());
    out.points = std::move(coarse.points);
    out.normals = std::move(coarse.normals);
    out.tree = KdTree(out.points);
  }
  return out;
}

// Scene points (camera frame) within `distance` of the template posed by T_model_camera.
std::vector<std::size_t> explained_points(const std::vector<Vec3>& points, const KdTree& dense,
                                          const Mat4& T_model_camera, double distance) {
  std::vector<std::size_t> out;
  Neighbor nearest;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (dense.nearest_within(transform_point(T_model_camera, points[i]), distance, nearest)) {
      out.push_back(i);
    }
  }
  return out;
}

// The information sum_i J_i^2 about each principal axis of the template through its centroid,
// where J_i = n_i . (a x (p_i - c)) is the derivative of a point-to-plane residual in the angle.
Vec3 rotation_information(const std::vector<Vec3>& model_points, const PoseTemplate& model,
                          double gate) {
  Vec3 info = Vec3::Zero();
  Neighbor nearest;
  for (const Vec3& p : model_points) {
    if (!model.dense().nearest_within(p, gate, nearest)) continue;
    const Vec3& n = model.dense_normals()[nearest.index];
    for (int a = 0; a < 3; ++a) {
      const double j = n.dot(model.axes().col(a).cross(p - model.centroid()));
      info[a] += j * j;
    }
  }
  return info;
}

// Fills in an object's pose and fit figures from its final ICP and the scene points it
// explains (camera frame).
void describe(DetectedObject& o, const IcpResult& fine, const std::vector<Vec3>& explained,
              const PoseTemplate& model) {
  o.T_camera_model = rigid_inverse(fine.T_target_source);
  o.centre_camera = transform_point(o.T_camera_model, model.centroid());
  o.fitness = fine.fitness;
  o.rmse_m = fine.rmse_m;
  o.icp_iterations = fine.iterations;
  o.converged = fine.converged;
  o.points = explained.size();
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& q : explained) centroid += q;
  o.surface_centroid_camera = centroid / static_cast<double>(std::max<std::size_t>(1, o.points));
}

// How much the spin about the long axis is constrained, from the scene points an object's final
// pose explains: sum J_i^2 about the long axis over the mean about the other two principal
// axes, with J_i = n_i . (a x (p_i - c)) a point-to-plane residual's derivative in the angle.
double axis_constraint(const DetectedObject& o, const std::vector<Vec3>& explained,
                       const PoseTemplate& model, double explain_distance) {
  const Mat4 T_model_camera = rigid_inverse(o.T_camera_model);
  std::vector<Vec3> in_model;
  in_model.reserve(explained.size());
  for (const Vec3& q : explained) in_model.push_back(transform_point(T_model_camera, q));
  const Vec3 info = rotation_information(in_model, model, explain_distance);
  const double others = 0.5 * (info[1] + info[2]);
  return others > 0.0 ? info[0] / others : 0.0;
}

struct Candidate {
  DetectedObject object;
  std::vector<std::size_t> explained;  // indices into the cluster's remaining points
  std::size_t score = 0;
};

// A detection and the scene points (camera frame) it explains: the joint refinement updates
// both, and the figures that need the points (ambiguity, visibility) are taken at the end.
struct Found {
  DetectedObject object;
  std::vector<Vec3> explained;
  std::size_t score = 0;
};

// Everything find_one needs that stays fixed over a scene.
struct SearchContext {
  const PoseTemplate& model;
  const DetectParams& params;
  const CoarseParams& coarse;
  const IcpParams& icp_fine;
  const DepthGrid& grid;
  const Plane& table;
  double explain_distance;
  double score_distance;
  double free_space_tolerance;
  double table_tolerance;
};

// A pose is plausible when the camera did not see through its camera-facing side (no more
// than max_free_space_violation of the camera-facing feature points lie further than the
// tolerance in front of the observed surface along their viewing ray) and it does not sink
// into the table (objects rest on it or on each other). One pass over the posed points.
bool plausible(const Mat4& T_camera_model, const SearchContext& ctx) {
  const PoseTemplate& model = ctx.model;
  const Mat3 R = T_camera_model.topLeftCorner<3, 3>();
  std::size_t facing = 0, violating = 0, below = 0;
  for (std::size_t i = 0; i < model.feature_points().size(); ++i) {
    const Vec3 q = transform_point(T_camera_model, model.feature_points()[i]);
    if (ctx.table.signed_distance_m(q) < -ctx.table_tolerance) ++below;
    if ((R * model.feature_normals()[i]).dot(-q) <= 0.0) continue;
    ++facing;
    const double z = ctx.grid.observed_z(q);
    if (z > 0.0 && z > q.z() + ctx.free_space_tolerance) ++violating;
  }
  const double violation =
      facing == 0 ? 1.0 : static_cast<double>(violating) / static_cast<double>(facing);
  return violation <= ctx.params.max_free_space_violation &&
         static_cast<double>(below) <=
             ctx.params.max_table_penetration * static_cast<double>(model.feature_points().size());
}

// The points of `points` within `radius` of `centre`, by their kd-tree.
std::vector<std::size_t> near_indices(const KdTree& tree, const Vec3& centre, double radius) {
  std::vector<std::size_t> out;
  tree.radius_indices(centre, radius, out);
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<Vec3> gather(const std::vector<Vec3>& points, const std::vector<std::size_t>& idx,
                         std::size_t max_points) {
  const std::size_t stride =
      std::max<std::size_t>(1, idx.size() / std::max<std::size_t>(1, max_points));
  std::vector<Vec3> out;
  for (std::size_t k = 0; k < idx.size(); k += stride) out.push_back(points[idx[k]]);
  return out;
}

// Milliseconds spent in each part of find_one, summed over calls.
struct MatchTimes {
  double features = 0, hypotheses = 0, verify = 0, refine = 0;
};

// The best pose of one template instance among `points` (camera frame), or score 0. Poses the
// same to detail::same_pose are one hypothesis, refined once.
Candidate find_one(const std::vector<Vec3>& points, const KdTree& points_tree,
                   const SearchContext& ctx, MatchTimes& times) {
  const PoseTemplate& model = ctx.model;
  const DetectParams& p = ctx.params;
  Candidate best;
  const bool voting = p.method == DetectMethod::kPointPairVoting;
  Stopwatch features_clock;
  const SceneFeatures sf = scene_features(points, model, !voting);
  times.features += features_clock.elapsed_ms();
  if (sf.normals.empty()) return best;
  Stopwatch hypotheses_clock;
  // Hypotheses as T_model_scene, the direction ICP runs in (scene points onto the template).
  std::vector<Mat4> hypotheses;
  if (voting) {
    for (const CoarseHypothesis& h : model.pairs().vote(sf.tree, sf.normals)) {
      hypotheses.push_back(rigid_inverse(h.T_target_source));
    }
  } else {
    const std::vector<Correspondence> matches = mutual_matches(sf.fpfh, model.features());
    for (const CoarseHypothesis& h :
         coarse_register(sf.points, model.feature_points(), matches, ctx.coarse).hypotheses) {
      hypotheses.push_back(h.T_target_source);
    }
  }
  times.hypotheses += hypotheses_clock.elapsed_ms();
  Stopwatch verify_clock;
  // Verification: a few ICP steps on the scene points near each hypothesis; a pose that puts
  // the template where the camera saw through is dropped, the rest scored by points explained.
  const double reach = model.radius_m() + ctx.icp_fine.max_distance_m;
  IcpParams verify = ctx.icp_fine;
  verify.max_iterations = p.verify_iterations;
  std::vector<std::pair<std::size_t, Mat4>> verified;
  for (const Mat4& T : hypotheses) {
    const std::vector<Vec3> local =
        gather(sf.points,
               near_indices(sf.tree, transform_point(rigid_inverse(T), model.centroid()), reach),
               p.max_icp_points);
    if (local.size() < 6) continue;
    const IcpResult r = icp(local, model.coarse(), model.feature_normals(), T, verify);
    if (!plausible(rigid_inverse(r.T_target_source), ctx)) continue;
    verified.emplace_back(
        explained_points(local, model.dense(), r.T_target_source, ctx.explain_distance).size(),
        r.T_target_source);
  }
  std::stable_sort(verified.begin(), verified.end(),
                   [](const auto& x, const auto& y) { return x.first > y.first; });
  times.verify += verify_clock.elapsed_ms();
  Stopwatch refine_clock;
  // Refinement, best verified first: full ICP on the nearby scene points only (so neighbours
  // do not pull) until refine_candidates distinct plausible poses have competed; the winner is
  // the one explaining most points within the tight score distance.
  IcpResult fine;
  std::vector<std::size_t> near;
  std::vector<Vec3> near_sample;  // the winner's ICP points, polished on below
  std::size_t best_fine = 0, refined = 0;
  std::vector<Mat4> tried;
  for (const auto& candidate : verified) {
    const Mat4& T = candidate.second;
    if (refined == p.refine_candidates) break;
    if (std::any_of(tried.begin(), tried.end(), [&](const Mat4& other) {
          return detail::same_pose(model, rigid_inverse(T), rigid_inverse(other),
                                   ctx.explain_distance);
        })) {
      continue;
    }
    tried.push_back(T);
    std::vector<std::size_t> n =
        near_indices(points_tree, transform_point(rigid_inverse(T), model.centroid()), reach);
    std::vector<Vec3> near_points = gather(points, n, p.max_icp_points);
    if (near_points.size() < 6) continue;
    const IcpResult r = icp(near_points, model.coarse(), model.feature_normals(), T, ctx.icp_fine);
    if (!plausible(rigid_inverse(r.T_target_source), ctx)) continue;
    ++refined;
    const std::size_t score =
        explained_points(near_points, model.dense(), r.T_target_source, ctx.score_distance).size();
    if (score > best_fine) {
      best_fine = score;
      fine = r;
      near = std::move(n);
      near_sample = std::move(near_points);
    }
  }
  if (best_fine == 0) {
    times.refine += refine_clock.elapsed_ms();
    return best;
  }
  // The winner polished on the dense samples, whose normals are the true surface's.
  {
    IcpParams polish = ctx.icp_fine;
    polish.max_iterations = p.polish_iterations;
    fine = icp(near_sample, model.dense(), model.dense_normals(), fine.T_target_source, polish);
  }
  times.refine += refine_clock.elapsed_ms();
  const std::vector<Vec3> all_near = gather(points, near, near.size());
  for (std::size_t k :
       explained_points(all_near, model.dense(), fine.T_target_source, ctx.explain_distance)) {
    best.explained.push_back(near[k]);
  }
  best.score = best.explained.size();
  std::vector<Vec3> explained;
  for (std::size_t i : best.explained) explained.push_back(points[i]);
  describe(best.object, fine, explained, model);
  return best;
}

// Explained voxels over the voxels of the camera-facing side of the posed template.
double visible_fraction(const DetectedObject& o, const std::vector<Vec3>& explained,
                        const PoseTemplate& model, double voxel) {
  std::vector<Vec3> facing;
  const Mat3 R = o.T_camera_model.topLeftCorner<3, 3>();
  const std::vector<Vec3>& pts = model.dense().points();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Vec3 p = transform_point(o.T_camera_model, pts[i]);
    if ((R * model.dense_normals()[i]).dot(-p) > 0.0) facing.push_back(p);
  }
  const std::size_t expected = occupied_voxels(facing, voxel);
  if (expected == 0) return 0.0;
  return std::min(
      1.0, static_cast<double>(occupied_voxels(explained, voxel)) / static_cast<double>(expected));
}

// Joint refinement: every point above the table goes to the posed object that explains it
// best, and each object is refitted to its own points only, so contact points of a neighbour
// no longer pull it (the greedy search gave them to whichever object was found first).
void joint_refinement(std::vector<Found>& objects, const std::vector<Vec3>& above,
                      const PoseTemplate& model, const SearchContext& ctx) {
  if (objects.size() < 2 || above.empty()) return;
  const KdTree tree(above);
  const double reach = model.radius_m() + ctx.explain_distance;
  IcpParams polish = ctx.icp_fine;  // the poses are close already: a few steps suffice
  polish.max_iterations = ctx.params.polish_iterations;
  for (int pass = 0; pass < ctx.params.joint_passes; ++pass) {
    std::vector<int> owner(above.size(), -1);
    std::vector<double> owner_sq(above.size(), ctx.explain_distance * ctx.explain_distance);
    Neighbor nearest;
    for (std::size_t k = 0; k < objects.size(); ++k) {
      const Mat4 T_model_camera = rigid_inverse(objects[k].object.T_camera_model);
      for (std::size_t i : near_indices(tree, objects[k].object.centre_camera, reach)) {
        // Bounded by the best owner so far: only a strictly closer object can take the point.
        if (model.dense().nearest_within(transform_point(T_model_camera, above[i]),
                                         std::sqrt(owner_sq[i]), nearest) &&
            nearest.squared_distance_m2 < owner_sq[i]) {
          owner_sq[i] = nearest.squared_distance_m2;
          owner[i] = static_cast<int>(k);
        }
      }
    }
    std::vector<std::vector<std::size_t>> owned(objects.size());  // increasing indices
    for (std::size_t i = 0; i < above.size(); ++i) {
      if (owner[i] >= 0) owned[static_cast<std::size_t>(owner[i])].push_back(i);
    }
    for (std::size_t k = 0; k < objects.size(); ++k) {
      const std::vector<std::size_t>& own = owned[k];
      if (own.size() < 6) continue;
      const IcpResult fine =
          icp(gather(above, own, ctx.params.max_icp_points), model.dense(), model.dense_normals(),
              rigid_inverse(objects[k].object.T_camera_model), polish);
      objects[k].explained = gather(above, own, own.size());
      describe(objects[k].object, fine, objects[k].explained, model);
    }
  }
}

}  // namespace

DetectResult detect_objects(const PoseTemplate& model, const PointCloud& scene,
                            const DetectParams& p) {
  if (scene.empty()) throw Error("scene has no points");
  if (p.threads < 0) throw Error("detection: threads must be 0 (every core) or more");
  if (p.method != DetectMethod::kPointPairVoting && !model.params().fpfh) {
    throw Error("an FPFH detect method needs a template built with TemplateParams::fpfh");
  }
  DetectResult out;
  out.input_points = scene.size();
  const double fv = model.feature_spacing_m();
  const double voxel = p.voxel_factor * fv;
  const double explain = p.explain_factor * fv;
  CoarseParams coarse = p.coarse;
  coarse.method =
      p.method == DetectMethod::kFpfhMaxClique ? CoarseMethod::kMaxClique : CoarseMethod::kRansac;
  coarse.inlier_distance_m = 2.0 * fv;
  coarse.min_edge_m = 0.1 * model.diameter_m();
  IcpParams icp_fine = p.icp;
  icp_fine.max_distance_m = 2.5 * fv;
  icp_fine.min_distance_m = 0.5 * fv;
  icp_fine.translation_tolerance_m = 1e-3 * fv;
  icp_fine.rotation_tolerance_rad = 1e-4;
  icp_fine.max_iterations = p.refine_iterations;

  Stopwatch plane_clock;
  PointCloud sample;
  const std::size_t stride = std::max<std::size_t>(1, scene.size() / p.plane_points);
  for (std::size_t i = 0; i < scene.size(); i += stride) sample.points.push_back(scene.points[i]);
  out.plane = fit_plane(sample, p.plane);
  const double margin = std::max(p.margin_sigma * out.plane.sigma_m, p.margin_floor_m);
  std::vector<Vec3> raised;
  for (const Vec3& q : scene.points) {
    if (out.plane.plane.signed_distance_m(q) > margin) raised.push_back(q);
  }
  out.timings_ms.emplace_back("plane", plane_clock.elapsed_ms());

  Stopwatch voxel_clock;
  PointCloud above;
  above.points = voxelize(raised, nullptr, voxel).points;
  if (p.remove_outliers && above.size() > p.outliers.k) {
    above = select_points(above, remove_statistical_outliers(above, p.outliers).kept);
  }
  out.above_plane = above.size();
  ClusterParams cp;
  cp.tolerance_m = p.cluster_factor * fv;
  const ClusterResult clusters = euclidean_clusters(above, cp);
  out.clusters = clusters.clusters.size();
  out.timings_ms.emplace_back("voxel_clusters", voxel_clock.elapsed_ms());

  // A fully visible template seen from above shows about half its surface.
  const double full_voxels = 0.5 * model.area_m2() / (voxel * voxel);
  const double floor_fraction = p.count == 0 ? p.min_fraction_auto : p.min_fraction_count;
  const auto min_points = static_cast<std::size_t>(floor_fraction * full_voxels);

  Stopwatch match_clock;
  const double median_z = median_depth(above.points);
  const DepthGrid grid(scene.points, voxel / std::max(median_z, voxel));
  MatchTimes times;
  const SearchContext context{model,
                              p,
                              coarse,
                              icp_fine,
                              grid,
                              out.plane.plane,
                              explain,
                              p.score_factor * fv,
                              p.free_space_factor * fv,
                              p.table_factor * fv};
  std::vector<Found> found;

  for (std::size_t c = 0; c < clusters.clusters.size(); ++c) {
    std::vector<Vec3> remaining;
    for (std::size_t i : clusters.clusters[c]) remaining.push_back(above.points[i]);
    while (remaining.size() >= min_points) {
      const KdTree remaining_tree(remaining);
      Candidate cand = find_one(remaining, remaining_tree, context, times);
      if (cand.score < min_points) break;
      Found f{cand.object, {}, cand.score};
      std::vector<bool> gone(remaining.size(), false);
      for (std::size_t i : cand.explained) {
        gone[i] = true;
        f.explained.push_back(remaining[i]);
      }
      f.object.cluster = c;
      found.push_back(std::move(f));
      std::vector<Vec3> rest;
      for (std::size_t i = 0; i < remaining.size(); ++i) {
        if (!gone[i]) rest.push_back(remaining[i]);
      }
      remaining = std::move(rest);
    }
    out.unexplained += remaining.size();
  }
  if (p.count > 0 && found.size() > p.count) {
    std::stable_sort(found.begin(), found.end(),
                     [](const auto& a, const auto& b) { return a.score > b.score; });
    for (std::size_t i = p.count; i < found.size(); ++i) out.unexplained += found[i].score;
    found.resize(p.count);
  }
  out.timings_ms.emplace_back("features", times.features);
  out.timings_ms.emplace_back("hypotheses", times.hypotheses);
  out.timings_ms.emplace_back("verify", times.verify);
  out.timings_ms.emplace_back("refine", times.refine);
  out.timings_ms.emplace_back("search", match_clock.elapsed_ms());
  Stopwatch joint_clock;
  joint_refinement(found, above.points, model, context);
  out.timings_ms.emplace_back("joint", joint_clock.elapsed_ms());
  Stopwatch spin_clock;
  const DepthGrid wide_grid = grid.widened();
  detail::SpinContext spin{model, wide_grid, out.plane.plane, p, icp_fine};
  spin.support_distance = p.support_factor * fv;
  spin.points_per_sample = (fv / voxel) * (fv / voxel);  // a feature sample covers fv^2
  // The spin is judged on the points off the view's depth edges (a band about a pixel wide:
  // cells of half a scene voxel), where every depth camera misplaces some; the silhouette
  // itself speaks through the free space. An edge: the neighbouring cell saw only depth
  // farther than twice the explain distance, beyond any step of the fruit's own surface.
  const DepthGrid edge_grid(scene.points, 0.5 * voxel / std::max(median_z, voxel));
  const auto settle = [&](Found& f) {
    std::vector<Vec3> inner;
    for (const Vec3& q : f.explained) {
      if (!edge_grid.at_edge(q, 2.0 * explain)) inner.push_back(q);
    }
    const detail::SpinResult r = detail::resolve_spin(f.object.T_camera_model, inner, spin);
    if (r.fit.iterations > 0) describe(f.object, r.fit, f.explained, model);
    f.object.axis_sigma_deg = r.sigma_deg;
    f.object.spin_weight = r.weight;
    f.object.alternatives = r.alternatives;
    f.object.clearance_m = r.clearance_m;
    f.object.on_table = r.on_table;
    f.object.height_m = out.plane.plane.signed_distance_m(f.object.centre_camera);
    f.object.visible_fraction = visible_fraction(f.object, f.explained, model, voxel);
    f.object.axis_constraint = axis_constraint(f.object, f.explained, model, explain);
  };
  if (p.threads == 1 || found.size() < 2) {
    for (Found& f : found) settle(f);
  } else {
    tbb::task_arena arena(p.threads > 0 ? p.threads : tbb::task_arena::automatic);
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, found.size(), [&](std::size_t i) { settle(found[i]); });
    });
  }
  for (const Found& f : found) out.objects.push_back(f.object);
  out.timings_ms.emplace_back("spin", spin_clock.elapsed_ms());
  assign_pick_order(out.objects, p.height_tie_factor * model.extents_m()[2]);
  return out;
}

DetectResult detect_mixed(const std::vector<const PoseTemplate*>& models, const PointCloud& scene,
                          const DetectParams& params) {
  if (models.empty()) throw Error("no template to detect");
  if (std::find(models.begin(), models.end(), nullptr) != models.end()) {
    throw Error("a null template");
  }
  DetectResult out;
  std::vector<DetectedObject> claims;
  double tie_m = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < models.size(); ++k) {
    DetectResult run = detect_objects(*models[k], scene, params);
    for (DetectedObject& o : run.objects) {
      o.template_index = k;
      claims.push_back(o);
    }
    if (k == 0) {
      // The first run's plane, counts and timings stand for the scene; its objects are claims.
      out = std::move(run);
      out.objects.clear();
    } else {
      out.unexplained = std::min(out.unexplained, run.unexplained);
      for (std::size_t t = 0; t < out.timings_ms.size() && t < run.timings_ms.size(); ++t) {
        out.timings_ms[t].second += run.timings_ms[t].second;
      }
    }
    tie_m = std::min(tie_m, params.height_tie_factor * models[k]->extents_m()[2]);
  }
  // Two claims on one fruit are compared on the same footing: scene points above the table
  // within a common distance (the smaller template's explain distance) of each posed surface,
  // less the camera-facing template samples the camera saw through (the widened depth grid).
  // The template's own counts would not do: its explain distance grows with its size.
  const double margin = std::max(params.margin_sigma * out.plane.sigma_m, params.margin_floor_m);
  std::vector<Vec3> above;
  for (const Vec3& q : scene.points) {
    if (out.plane.plane.signed_distance_m(q) > margin) above.push_back(q);
  }
  const KdTree above_tree(above);
  const double median_z = median_depth(above);
  std::vector<DepthGrid> grids;  // per template: cells of half its scene voxel, widened
  for (const PoseTemplate* m : models) {
    const double cell = m->feature_spacing_m();
    grids.push_back(DepthGrid(scene.points, 0.5 * cell / std::max(median_z, cell)).widened());
  }
  // The above-table points a claim explains within `distance`, sorted.
  const auto explained_by = [&](const DetectedObject& o, double distance) {
    const PoseTemplate& m = *models[o.template_index];
    const Mat4 T_model_camera = rigid_inverse(o.T_camera_model);
    std::vector<std::size_t> out_indices;
    Neighbor nearest;
    for (std::size_t i : near_indices(above_tree, o.centre_camera, m.radius_m() + distance)) {
      if (m.dense().nearest_within(transform_point(T_model_camera, above[i]), distance, nearest)) {
        out_indices.push_back(i);
      }
    }
    return out_indices;
  };
  const auto support = [&](const DetectedObject& o, double distance) {
    const PoseTemplate& m = *models[o.template_index];
    const std::size_t explained = explained_by(o, distance).size();
    const DepthGrid& grid = grids[o.template_index];
    const Mat3 R = o.T_camera_model.topLeftCorner<3, 3>();
    std::size_t facing = 0, seen_through = 0;
    for (std::size_t i = 0; i < m.feature_points().size(); ++i) {
      const Vec3 q = transform_point(o.T_camera_model, m.feature_points()[i]);
      if ((R * m.feature_normals()[i]).dot(-q) <= 0.0) continue;
      ++facing;
      const double z = grid.observed_z(q);
      if (z > 0.0 && z > q.z() + distance) ++seen_through;
    }
    // A seen-through sample stands for as many points as each of the others gathered.
    const double per_sample =
        static_cast<double>(explained) / std::max(1.0, static_cast<double>(facing - seen_through));
    return static_cast<double>(explained) - per_sample * static_cast<double>(seen_through);
  };
  const auto explain_of = [&](const DetectedObject& o) {
    return params.explain_factor * models[o.template_index]->feature_spacing_m();
  };
  // Two claims are on one fruit when, at the smaller explain distance of the two, more than
  // half the points of the one explaining fewer are also the other's.
  for (const DetectedObject& c : claims) {
    std::size_t rival = out.objects.size(), most = 0;
    for (std::size_t k = 0; k < out.objects.size(); ++k) {
      const double common = std::min(explain_of(c), explain_of(out.objects[k]));
      const std::vector<std::size_t> mine = explained_by(c, common);
      const std::vector<std::size_t> theirs = explained_by(out.objects[k], common);
      std::vector<std::size_t> both;
      std::set_intersection(mine.begin(), mine.end(), theirs.begin(), theirs.end(),
                            std::back_inserter(both));
      if (2 * both.size() > std::min(mine.size(), theirs.size()) && both.size() > most) {
        rival = k;
        most = both.size();
      }
    }
    if (rival == out.objects.size()) {
      out.objects.push_back(c);
      continue;
    }
    const double common = std::min(explain_of(c), explain_of(out.objects[rival]));
    if (support(c, common) > support(out.objects[rival], common)) out.objects[rival] = c;
  }
  if (params.count > 0 && out.objects.size() > params.count) {
    std::stable_sort(out.objects.begin(), out.objects.end(),
                     [](const auto& a, const auto& b) { return a.points > b.points; });
    out.objects.resize(params.count);
  }
  assign_pick_order(out.objects, tie_m);
  return out;
}

}  // namespace fruitmesh
