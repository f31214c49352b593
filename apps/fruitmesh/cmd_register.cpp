// fruitmesh register --template MESH --scene CLOUD: every instance of the template in a
// camera-frame scene of a pile on a table, its 6-DoF pose and the order to pick them in.

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "fruitmesh/core/cloud_io.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/register/pile.hpp"

namespace fruitmesh::cli {
namespace {

struct RegisterOptions {
  std::vector<std::string> templates;
  std::vector<std::string> template_caches;
  std::string scene;
  std::size_t count = 0;
  std::string base_camera;
  std::string method = "ppf";
  bool json = false;
};

Json matrix_json(const Mat4& T) {
  Json rows = Json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  return rows;
}

void run_register(const RegisterOptions& o) {
  const std::optional<Mat4> T_base_camera =
      o.base_camera.empty() ? std::nullopt : std::optional<Mat4>(read_transform(o.base_camera));
  Stopwatch total;
  Stopwatch load_clock;
  const PointCloud scene = read_cloud(o.scene).cloud;
  const double load_ms = load_clock.elapsed_ms();
  // The templates' time holds reading their meshes, or their caches.
  Stopwatch template_clock;
  const std::vector<std::unique_ptr<PoseTemplate>> models =
      prepare_templates(o.templates, o.template_caches, TemplateParams{.fpfh = o.method != "ppf"});
  std::vector<const PoseTemplate*> model_list;
  for (const auto& model : models) model_list.push_back(model.get());
  const double template_ms = template_clock.elapsed_ms();
  DetectParams params;
  params.count = o.count;
  params.method = o.method == "fpfh-ransac"   ? DetectMethod::kFpfhRansac
                  : o.method == "fpfh-clique" ? DetectMethod::kFpfhMaxClique
                                              : DetectMethod::kPointPairVoting;
  DetectResult result;
  Stopwatch detect_clock;
  try {
    result = model_list.size() == 1 ? detect_objects(*model_list.front(), scene, params)
                                    : detect_mixed(model_list, scene, params);
  } catch (const Error& e) {
    throw Error(o.scene + ": " + e.what());
  }
  const double detect_ms = detect_clock.elapsed_ms();

  const Mat4 T_out_camera = T_base_camera ? *T_base_camera : Mat4::Identity();
  if (!o.json) {
    std::printf("%s: %zu objects (%s frame), %zu clusters, %.1f ms\n", o.scene.c_str(),
                result.objects.size(), T_base_camera ? "base" : "camera", result.clusters,
                total.elapsed_ms());
    for (const DetectedObject& d : result.objects) {
      const Mat4 T = T_out_camera * d.T_camera_model;
      const Vec3 c = (T_out_camera * d.centre_camera.homogeneous()).head<3>() * kMmPerM;
      const Vec3 e = euler_xyz_deg(T.topLeftCorner<3, 3>());
      std::printf(
          "  #%d at (%.1f, %.1f, %.1f) mm, angles (%.1f, %.1f, %.1f) deg, fitness %.2f, rmse "
          "%.2f mm, visible %.0f%%, long-axis spin sigma %.1f deg, %zu alternative spins, on "
          "%s%s%s\n",
          d.pick_order, c.x(), c.y(), c.z(), e.x(), e.y(), e.z(), d.fitness, d.rmse_m * kMmPerM,
          100.0 * d.visible_fraction, d.axis_sigma_deg, d.alternatives.size(),
          d.on_table ? "the table" : "another object", o.templates.size() > 1 ? ", " : "",
          o.templates.size() > 1 ? o.templates[d.template_index].c_str() : "");
    }
    return;
  }
  Json j;
  j["template"] = o.templates.front();
  j["scene"] = o.scene;
  j["frame"] = T_base_camera ? "base" : "camera";
  j["method"] = o.method;
  Json objects = Json::array();
  for (const DetectedObject& d : result.objects) {
    const Mat4 T = T_out_camera * d.T_camera_model;
    Json object;
    object["T_camera_model"] = matrix_json(d.T_camera_model);
    if (T_base_camera) object["T_base_model"] = matrix_json(T);
    object["position_mm"] =
        vec_json((T_out_camera * d.centre_camera.homogeneous()).head<3>(), kMmPerM);
    object["euler_deg"] = vec_json(euler_xyz_deg(T.topLeftCorner<3, 3>()));
    object["fitness"] = d.fitness;
    object["rmse_mm"] = d.rmse_m * kMmPerM;
    object["pick_order"] = d.pick_order;
    object["surface_centroid_mm"] =
        vec_json((T_out_camera * d.surface_centroid_camera.homogeneous()).head<3>(), kMmPerM);
    object["height_mm"] = d.height_m * kMmPerM;
    object["visible_fraction"] = d.visible_fraction;
    object["points"] = d.points;
    object["axis_ambiguity"] = {{"sigma_deg", d.axis_sigma_deg}, {"constraint", d.axis_constraint}};
    object["score"] = d.spin_weight;
    Json alternatives = Json::array();
    for (const PoseAlternative& a : d.alternatives) {
      Json alternative;
      alternative["T_camera_model"] = matrix_json(a.T_camera_model);
      if (T_base_camera) alternative["T_base_model"] = matrix_json(T_out_camera * a.T_camera_model);
      alternative["score"] = a.weight;
      alternatives.push_back(alternative);
    }
    object["alternatives"] = alternatives;
    object["support"] = d.on_table ? "table" : "other";
    object["clearance_mm"] = d.clearance_m * kMmPerM;
    object["icp"] = {{"iterations", d.icp_iterations}, {"converged", d.converged}};
    object["cluster"] = d.cluster;
    object["template"] = o.templates[d.template_index];
    objects.push_back(object);
  }
  j["objects"] = objects;
  Json templates = Json::array();
  for (std::size_t k = 0; k < models.size(); ++k) {
    templates.push_back({{"file", o.templates[k]},
                         {"centroid_m", vec_json(models[k]->centroid())},
                         {"long_axis", vec_json(models[k]->long_axis())},
                         {"diameter_m", models[k]->diameter_m()},
                         {"feature_spacing_m", models[k]->feature_spacing_m()}});
  }
  j["template_model"] = templates.front();
  j["template_model"].erase("file");
  j["templates"] = templates;
  j["points"] = {{"input", result.input_points},
                 {"above_plane", result.above_plane},
                 {"unexplained", result.unexplained}};
  j["clusters"] = result.clusters;
  j["plane"] = {{"normal", vec_json(result.plane.plane.normal)},
                {"d_m", result.plane.plane.d_m},
                {"sigma_mm", result.plane.sigma_m * kMmPerM}};
  j["timings_ms"] = timings_json({{"load", load_ms}, {"template", template_ms}}, result.timings_ms,
                                 {{"detect", detect_ms}, {"total", total.elapsed_ms()}});
  print_json(j);
}

}  // namespace

void register_register(CLI::App& root) {
  const auto [cmd, o] = add_command(
      root, "register", "Poses of every instance of a template mesh in a pile, and the pick order",
      run_register);
  cmd->add_option("--template", o->templates,
                  "Template mesh (.ply .obj .off .stl), metres; give it several times for a pile "
                  "of mixed fruit (each object labelled with its template)")
      ->required();
  add_template_cache_option(*cmd, o->template_caches);
  cmd->add_option("--scene", o->scene, "Scene cloud (.ply .pcd .xyz), camera frame, metres")
      ->required();
  cmd->add_option("--count", o->count, "Objects to find (default 0: as many as are found)");
  cmd->add_option("--T-base-camera", o->base_camera,
                  "4x4 JSON (robot base from camera): report poses in the base frame");
  cmd->add_option("--method", o->method,
                  "Pose hypotheses: ppf (point-pair voting, default), fpfh-ransac, fpfh-clique")
      ->check(CLI::IsMember({"ppf", "fpfh-ransac", "fpfh-clique"}));
  add_json_flag(*cmd, o->json);
}

}  // namespace fruitmesh::cli
