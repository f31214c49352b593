// fruitmesh estimate INPUT: one view of a fruit on a plane in; its volume, its weight (with a
// calibrated model) and, with --mesh-out, its closed surface out.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "fruitmesh/core/cloud_io.hpp"
#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/pipeline/estimate.hpp"
#include "fruitmesh/weight/models.hpp"

namespace fruitmesh::cli {
namespace {

struct EstimateOptions {
  std::string input;
  std::string intrinsics;
  std::string rgb;
  std::string roi;
  std::string mask;
  std::optional<int> label;
  bool all = false;
  PipelineOptions pipeline;
  std::string model;
  std::string mesh_out;
  std::string units = "m";
  bool json = false;
};

/// A pixel rectangle [u0, u1) x [v0, v1).
struct PixelBox {
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;
};

PixelBox parse_roi(const std::string& text, int width, int height) {
  PixelBox box;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d,%d,%d,%d%c", &box.u0, &box.v0, &box.u1, &box.v1, &tail) != 4) {
    throw Error("--roi '" + text + "' is not U0,V0,U1,V1 (four whole pixel numbers)");
  }
  if (box.u0 >= box.u1 || box.v0 >= box.v1) {
    throw Error("--roi " + text + " is empty (it is half-open: U0 < U1 and V0 < V1)");
  }
  if (box.u0 < 0 || box.v0 < 0 || box.u1 > width || box.v1 > height) {
    throw Error("--roi " + text + " reaches outside the " + std::to_string(width) + "x" +
                std::to_string(height) + " image");
  }
  return box;
}

/// The input cloud and, for a depth image, each point's pixel and the user's region.
struct LoadedInput {
  PointCloud cloud;
  std::vector<std::uint32_t> pixels;  ///< per point, v * width + u (depth images only)
  int width = 0;                      ///< image width (depth images only)
  ObjectChoice choice;
  /// With --all on a depth image, the frame itself, not yet a cloud: estimate_frame_objects
  /// back-projects only what is not table (then `cloud` and `pixels` stay empty).
  std::optional<DepthImage> frame;
  std::optional<ColorImage> frame_color;
};

LoadedInput load_input(const EstimateOptions& o) {
  LoadedInput in;
  const bool image = lowercase_extension(o.input) == "png";
  if (!image) {
    for (const auto& [given, name] :
         {std::pair{!o.intrinsics.empty(), "--intrinsics"}, std::pair{!o.rgb.empty(), "--rgb"},
          std::pair{!o.roi.empty(), "--roi"}, std::pair{!o.mask.empty(), "--mask"}}) {
      if (given) throw Error(std::string(name) + " goes with a depth PNG input only");
    }
    in.cloud = read_cloud(o.input).cloud;
  } else {
    if (o.intrinsics.empty()) throw Error(o.input + ": a depth PNG needs --intrinsics FILE");
    if (o.label && o.mask.empty()) throw Error("--label goes with --mask");
    DepthImage depth = read_depth_image(o.input, o.intrinsics);
    const int width = depth.intrinsics.width, height = depth.intrinsics.height;
    if (o.all && o.units == "m") {
      in.width = width;
      if (!o.rgb.empty()) in.frame_color = read_color_image(o.rgb);
      in.frame = std::move(depth);
      return in;
    }
    DepthCloud depth_cloud = depth_to_cloud_with_pixels(depth);
    if (!o.rgb.empty()) attach_colors(depth_cloud, read_color_image(o.rgb), width, height, o.rgb);
    in.cloud = std::move(depth_cloud.cloud);
    in.pixels = std::move(depth_cloud.pixels);
    in.width = width;
    std::vector<std::uint8_t> pixel_ok;  // per pixel: inside the region and the mask
    if (!o.roi.empty()) {
      const PixelBox box = parse_roi(o.roi, width, height);
      pixel_ok.assign(static_cast<std::size_t>(width) * height, 0);
      for (int v = box.v0; v < box.v1; ++v) {
        for (int u = box.u0; u < box.u1; ++u) pixel_ok[static_cast<std::size_t>(v) * width + u] = 1;
      }
    }
    if (!o.mask.empty()) {
      const LabelImage mask = read_label_image(o.mask);
      if (mask.width != width || mask.height != height) {
        throw Error(o.mask + ": mask is " + std::to_string(mask.width) + "x" +
                    std::to_string(mask.height) + " but the depth image " + std::to_string(width) +
                    "x" + std::to_string(height));
      }
      if (pixel_ok.empty()) pixel_ok.assign(mask.labels.size(), 1);
      std::size_t labelled = 0;
      for (std::size_t i = 0; i < mask.labels.size(); ++i) {
        const bool in_mask = o.label ? mask.labels[i] == *o.label : mask.labels[i] != 0;
        labelled += in_mask;
        pixel_ok[i] = pixel_ok[i] && in_mask;
      }
      if (labelled == 0) {
        throw Error(o.mask + (o.label
                                  ? ": label " + std::to_string(*o.label) + " is not in the mask"
                                  : std::string(": the mask has no non-zero pixel")));
      }
      in.choice.only_eligible_points = true;
    } else if (o.label) {
      throw Error("--label goes with --mask");
    }
    if (!pixel_ok.empty()) {
      in.choice.eligible.resize(in.pixels.size());
      std::size_t eligible = 0;
      for (std::size_t i = 0; i < in.pixels.size(); ++i) {
        in.choice.eligible[i] = pixel_ok[in.pixels[i]];
        eligible += in.choice.eligible[i];
      }
      if (eligible == 0) throw Error(o.input + ": no pixel with depth in the region and mask");
    }
  }
  if (o.units == "mm") {
    for (Vec3& p : in.cloud.points) p *= 1e-3;
  }
  return in;
}

/// The pixel box [u0, v0, u1, v1) of the fruit's points, `pixels` holding each point's pixel
/// in an image `width` wide.
Json bbox_json(const std::vector<std::uint32_t>& pixels, int width,
               const std::vector<std::size_t>& fruit_indices) {
  int u0 = std::numeric_limits<int>::max(), v0 = u0, u1 = -1, v1 = -1;
  for (std::size_t i : fruit_indices) {
    const int u = static_cast<int>(pixels[i] % width);
    const int v = static_cast<int>(pixels[i] / width);
    u0 = std::min(u0, u);
    v0 = std::min(v0, v);
    u1 = std::max(u1, u + 1);
    v1 = std::max(v1, v + 1);
  }
  return Json::array({u0, v0, u1, v1});
}

Json points_json(const SegmentCounts& points) {
  return {{"input", points.input}, {"plane", points.plane}, {"fruit", points.fruit}};
}

/// Every key of one fruit's JSON (docs/cli.md's estimate contract).
Json fruit_json(const EstimateOptions& o, const EstimateResult& result,
                const std::optional<WeightModel>& model, const std::optional<double>& weight_g) {
  Json j;
  j["volume_cm3"] = result.features.volume_cm3;
  j["weight_g"] = weight_g ? Json(*weight_g) : Json(nullptr);
  j["depth_m"] = result.features.depth_m;
  j["support"] = result.on_table ? "table" : "none";
  j["z_plane_m"] = result.on_table ? Json(result.z_plane_m) : Json(nullptr);
  j["aabb_m"] = {{"min", vec_json(result.aabb_min)}, {"max", vec_json(result.aabb_max)}};
  j["watertight"] = result.watertight;
  j["method"] = o.pipeline.method;
  j["method_used"] = strategy_name(result.strategy);
  j["points"] = points_json(result.points);
  j["model"] = model ? Json(weight_model_name(model->kind)) : Json(nullptr);
  j["completion"] = {{"iterations", result.completion_iterations},
                     {"converged", result.completion_converged},
                     {"plane", result.completion_plane}};
  j["other_clusters"] = result.other_clusters;
  j["other_objects"] = {{"count", result.other_clusters}, {"points", result.other_points}};
  j["centroid_m"] = vec_json(result.centroid_camera);
  return j;
}

std::string mesh_path_for(const std::string& pattern, std::size_t id) {
  std::string path = pattern;
  for (std::size_t at = path.find("{id}"); at != std::string::npos; at = path.find("{id}")) {
    path.replace(at, 4, std::to_string(id));
  }
  return path;
}

void run_estimate_all(const EstimateOptions& o, const LoadedInput& in, const EstimateParams& params,
                      const std::optional<WeightModel>& model, double load_ms,
                      const Stopwatch& total) {
  SceneEstimate scene;
  DepthCloud frame_cloud;  // the points a frame's objects index, with their pixels
  try {
    if (in.frame) {
      FrameEstimate frame = estimate_frame_objects(
          *in.frame, params, in.frame_color ? &*in.frame_color : nullptr, o.rgb);
      scene = std::move(frame.scene);
      frame_cloud = std::move(frame.cloud);
    } else {
      scene = estimate_objects(in.cloud, params);
    }
  } catch (const Error& e) {
    throw Error(o.input + ": " + e.what());
  }
  const std::vector<std::uint32_t>& pixels = in.frame ? frame_cloud.pixels : in.pixels;
  Json fruits = Json::array();
  std::vector<std::pair<std::string, const Mesh*>> meshes;
  for (std::size_t id = 0; id < scene.objects.size(); ++id) {
    const ObjectEstimate& object = scene.objects[id];
    const EstimateResult& r = object.result;
    Json j;
    if (object.ok) {
      const std::optional<double> weight_g =
          model ? std::optional<double>(predict_weight_g(*model, r.features)) : std::nullopt;
      j = fruit_json(o, r, model, weight_g);
      if (!o.mesh_out.empty()) meshes.emplace_back(mesh_path_for(o.mesh_out, id), &r.mesh_camera);
    } else {
      j["volume_cm3"] = nullptr;
      j["weight_g"] = nullptr;
      j["error"] = object.error;
      j["points"] = points_json(r.points);
      j["centroid_m"] = vec_json(r.centroid_camera);
    }
    j["id"] = id;
    if (!pixels.empty()) j["bbox_px"] = bbox_json(pixels, in.width, r.fruit_indices);
    fruits.push_back(std::move(j));
  }
  for (const auto& [path, mesh] : meshes) write_mesh(path, *mesh);
  if (!o.json) {
    std::printf("%s: %zu objects above the table (%s)\n", o.input.c_str(), scene.objects.size(),
                o.pipeline.method.c_str());
    for (std::size_t id = 0; id < fruits.size(); ++id) {
      const Json& f = fruits[id];
      const Vec3 c = scene.objects[id].result.centroid_camera;
      if (!scene.objects[id].ok) {
        std::printf("  %zu: %zu points at (%.3f, %.3f, %.3f) m: %s\n", id,
                    f["points"]["fruit"].get<std::size_t>(), c.x(), c.y(), c.z(),
                    f["error"].get<std::string>().c_str());
        continue;
      }
      std::printf("  %zu: volume %.2f cm^3", id, f["volume_cm3"].get<double>());
      if (!f["weight_g"].is_null()) std::printf(", weight %.2f g", f["weight_g"].get<double>());
      std::printf(", %zu points at (%.3f, %.3f, %.3f) m\n", f["points"]["fruit"].get<std::size_t>(),
                  c.x(), c.y(), c.z());
    }
    for (const auto& [path, mesh] : meshes) std::printf("  mesh: %s\n", path.c_str());
    std::printf("  %.1f ms\n", total.elapsed_ms());
    return;
  }
  Json j;
  j["fruits"] = std::move(fruits);
  j["timings_ms"] =
      timings_json({{"load", load_ms}}, scene.timings_ms, {{"total", total.elapsed_ms()}});
  print_json(j);
}

void run_estimate(const EstimateOptions& o) {
  const EstimateParams params = estimate_params(o.pipeline);
  // Read the model before the work, so a bad model file fails fast and writes nothing.
  const std::optional<WeightModel> model =
      o.model.empty() ? std::nullopt : std::optional<WeightModel>(read_weight_model(o.model));
  if (!o.mesh_out.empty()) mesh_format_from_path(o.mesh_out);  // refuse a bad extension early
  if (o.all && (!o.roi.empty() || !o.mask.empty())) {
    throw Error("--all measures every object of the frame: it takes no --roi or --mask");
  }
  if (o.all && !o.mesh_out.empty() && o.mesh_out.find("{id}") == std::string::npos) {
    throw Error("--mesh-out " + o.mesh_out +
                " needs {id} in its name with --all (one mesh a fruit)");
  }

  Stopwatch total;
  Stopwatch load_clock;
  const LoadedInput in = load_input(o);
  const double load_ms = load_clock.elapsed_ms();
  if (o.all) {
    run_estimate_all(o, in, params, model, load_ms, total);
    return;
  }
  EstimateResult result;
  try {
    result = estimate_fruit(in.cloud, params, in.choice);
  } catch (const Error& e) {
    throw Error(o.input + ": " + e.what());
  }
  const std::optional<double> weight_g =
      model ? std::optional<double>(predict_weight_g(*model, result.features)) : std::nullopt;
  if (!o.mesh_out.empty()) write_mesh(o.mesh_out, result.mesh_camera);

  if (!o.json) {
    const FruitFeatures& f = result.features;
    std::printf("%s: %s volume %.2f cm^3", o.input.c_str(), strategy_name(result.strategy),
                f.volume_cm3);
    if (weight_g) {
      std::printf(", weight %.2f g (%s)\n", *weight_g, weight_model_name(model->kind));
    } else {
      std::printf(", weight n/a (no --model)\n");
    }
    std::printf("  depth %.4f m, ", f.depth_m);
    if (result.on_table) {
      std::printf("plane at z = %.4f m", result.z_plane_m);
    } else {
      std::printf("no table");
    }
    std::printf(", box %.1f x %.1f x %.1f mm\n", f.aabb_x_m * 1e3, f.aabb_y_m * 1e3,
                f.aabb_z_m * 1e3);
    std::printf("  points: %zu input, %zu plane, %zu fruit; watertight %s; %.1f ms\n",
                result.points.input, result.points.plane, result.points.fruit,
                yes_no(result.watertight), total.elapsed_ms());
    if (result.other_clusters > 0) {
      std::printf("  other objects: %zu (", result.other_clusters);
      for (std::size_t k = 0; k < result.other_points.size(); ++k) {
        std::printf("%s%zu", k ? ", " : "", result.other_points[k]);
      }
      std::printf(" points)\n");
    }
    if (!o.mesh_out.empty()) std::printf("  mesh: %s\n", o.mesh_out.c_str());
    return;
  }
  Json j = fruit_json(o, result, model, weight_g);
  if (!in.pixels.empty()) j["bbox_px"] = bbox_json(in.pixels, in.width, result.fruit_indices);
  j["timings_ms"] =
      timings_json({{"load", load_ms}}, result.timings_ms, {{"total", total.elapsed_ms()}});
  print_json(j);
}

}  // namespace

void register_estimate(CLI::App& root) {
  const auto [cmd, o] = add_command(
      root, "estimate", "Volume and weight of one fruit from one view (paper 000's pipeline)",
      run_estimate);
  cmd->add_option("INPUT", o->input,
                  "Cloud (.ply .pcd .xyz) in the camera frame, or a 16-bit depth .png")
      ->required();
  cmd->add_option("--intrinsics", o->intrinsics,
                  "Intrinsics of a depth PNG input: fruitmesh, Open3D, RealSense or ROS "
                  "CameraInfo, JSON or YAML (docs/formats.md)");
  cmd->add_option("--rgb", o->rgb, "Colour PNG aligned with the depth PNG: colours every point");
  cmd->add_option("--roi", o->roi,
                  "U0,V0,U1,V1: the fruit is the largest object in these pixels (half-open)");
  cmd->add_option("--mask", o->mask,
                  "Instance label PNG (8 or 16 bit) of the depth's size: the fruit is its pixels");
  cmd->add_option("--label", o->label,
                  "With --mask: the label of the fruit (default: any non-zero)");
  cmd->add_flag("--all", o->all, "Measure every object above the table (JSON 'fruits')");
  add_pipeline_options(*cmd, o->pipeline);
  cmd->add_option("--model", o->model, "Weight model JSON from 'fruitmesh calibrate'");
  cmd->add_option("--mesh-out", o->mesh_out, "Write the closed fruit mesh (camera frame, metres)");
  cmd->add_option("--units", o->units, "Units of the input cloud: m (default) or mm")
      ->check(CLI::IsMember({"m", "mm"}));
  add_json_flag(*cmd, o->json);
}

}  // namespace fruitmesh::cli
