// fruitmesh estimate INPUT: one view of a fruit on a plane in; its volume, its weight (with a
// calibrated model) and, with --mesh-out, its closed surface out.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "fruitmesh/core/cloud_io.hpp"
#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/weight/estimate.hpp"
#include "fruitmesh/weight/models.hpp"

namespace fruitmesh::cli {
namespace {

struct EstimateOptions {
  std::string input;
  std::string intrinsics;
  PipelineOptions pipeline;
  std::string model;
  std::string mesh_out;
  std::string units = "m";
  bool json = false;
};

PointCloud load_input(const EstimateOptions& o) {
  PointCloud cloud;
  if (lowercase_extension(o.input) == "png") {
    if (o.intrinsics.empty()) throw Error(o.input + ": a depth PNG needs --intrinsics FILE.json");
    cloud = depth_to_cloud(read_depth_image(o.input, o.intrinsics));
  } else {
    if (!o.intrinsics.empty()) throw Error("--intrinsics goes with a depth PNG input only");
    cloud = read_cloud(o.input).cloud;
  }
  if (o.units == "mm") {
    for (Vec3& p : cloud.points) p *= 1e-3;
  }
  return cloud;
}

Json vec_json(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }

void run_estimate(const EstimateOptions& o) {
  const EstimateParams params = estimate_params(o.pipeline);
  // Read the model before the work, so a bad model file fails fast and writes nothing.
  const std::optional<WeightModel> model =
      o.model.empty() ? std::nullopt : std::optional<WeightModel>(read_weight_model(o.model));
  if (!o.mesh_out.empty()) mesh_format_from_path(o.mesh_out);  // refuse a bad extension early

  Stopwatch total;
  Stopwatch load_clock;
  const PointCloud cloud = load_input(o);
  const double load_ms = load_clock.elapsed_ms();
  EstimateResult result;
  try {
    result = estimate_fruit(cloud, params);
  } catch (const Error& e) {
    throw Error(o.input + ": " + e.what());
  }
  const std::optional<double> weight_g =
      model ? std::optional<double>(predict_weight_g(*model, result.features)) : std::nullopt;
  if (!o.mesh_out.empty()) write_mesh(o.mesh_out, result.mesh_camera);

  if (!o.json) {
    const FruitFeatures& f = result.features;
    std::printf("%s: %s volume %.2f cm^3", o.input.c_str(), o.pipeline.method.c_str(),
                f.volume_cm3);
    if (weight_g) {
      std::printf(", weight %.2f g (%s)\n", *weight_g, weight_model_name(model->kind));
    } else {
      std::printf(", weight n/a (no --model)\n");
    }
    std::printf("  depth %.4f m, plane at z = %.4f m, box %.1f x %.1f x %.1f mm\n", f.depth_m,
                result.z_plane_m, f.aabb_x_m * 1e3, f.aabb_y_m * 1e3, f.aabb_z_m * 1e3);
    std::printf("  points: %zu input, %zu plane, %zu fruit; watertight %s; %.1f ms\n",
                result.points.input, result.points.plane, result.points.fruit,
                yes_no(result.watertight), total.elapsed_ms());
    if (!o.mesh_out.empty()) std::printf("  mesh: %s\n", o.mesh_out.c_str());
    return;
  }
  Json j;
  j["volume_cm3"] = result.features.volume_cm3;
  j["weight_g"] = weight_g ? Json(*weight_g) : Json(nullptr);
  j["depth_m"] = result.features.depth_m;
  j["z_plane_m"] = result.z_plane_m;
  j["aabb_m"] = {{"min", vec_json(result.aabb_min)}, {"max", vec_json(result.aabb_max)}};
  j["watertight"] = result.watertight;
  j["method"] = o.pipeline.method;
  j["points"] = {{"input", result.points.input},
                 {"plane", result.points.plane},
                 {"fruit", result.points.fruit}};
  j["model"] = model ? Json(weight_model_name(model->kind)) : Json(nullptr);
  j["completion"] = {{"iterations", result.completion_iterations},
                     {"converged", result.completion_converged},
                     {"plane", result.completion_plane}};
  j["other_clusters"] = result.other_clusters;
  Json timings;
  timings["load"] = load_ms;
  for (const auto& [stage, ms] : result.timings_ms) timings[stage] = ms;
  timings["total"] = total.elapsed_ms();
  j["timings_ms"] = timings;
  print_json(j);
}

}  // namespace

void register_estimate(CLI::App& root) {
  auto o = std::make_shared<EstimateOptions>();
  CLI::App* cmd = root.add_subcommand(
      "estimate", "Volume and weight of one fruit from one view (paper 000's pipeline)");
  cmd->add_option("INPUT", o->input,
                  "Cloud (.ply .pcd .xyz) in the camera frame, or a 16-bit depth .png")
      ->required();
  cmd->add_option("--intrinsics", o->intrinsics, "Intrinsics JSON for a depth PNG input");
  add_pipeline_options(*cmd, o->pipeline);
  cmd->add_option("--model", o->model, "Weight model JSON from 'fruitmesh calibrate'");
  cmd->add_option("--mesh-out", o->mesh_out, "Write the closed fruit mesh (camera frame, metres)");
  cmd->add_option("--units", o->units, "Units of the input cloud: m (default) or mm")
      ->check(CLI::IsMember({"m", "mm"}));
  cmd->add_flag("--json", o->json, "Print one JSON object instead of text");
  cmd->callback([o] { run_estimate(*o); });
}

}  // namespace fruitmesh::cli
