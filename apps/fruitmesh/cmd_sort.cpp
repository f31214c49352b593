// fruitmesh sort: paper 001's sorting flow (Fig. 5). Every fruit of a frame registered against
// its template, graded from its own pixels of the colour image, and listed in pick order with
// its pose and where it will be when the robot gets there on a moving belt.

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
#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/grade/maturity.hpp"
#include "fruitmesh/grade/sorting.hpp"

namespace fruitmesh::cli {
namespace {

/// A scene point belongs to a fruit when it lies this close to the posed template: a few
/// times a depth camera's noise at grading distances, well under a fruit's size.
constexpr double kOwnPointDistanceM = 3e-3;
/// Fewer own pixels than this leave too little of a fruit to grade its colour.
constexpr std::size_t kMinGradePixels = 50;
/// Two frames' fruit centres agree on the belt's displacement within this: registration is
/// good to about a millimetre (docs/registration.md), so 5 mm separates agreement from chance.
constexpr double kBeltToleranceM = 5e-3;
/// The belt's shift is refined on about this many of the earlier frame's fruit points: enough
/// that the sensor's noise averages out far below a registration's error, few enough to take
/// a few milliseconds.
constexpr std::size_t kRefinePoints = 5000;

struct SortOptions {
  std::vector<std::string> templates;
  std::vector<std::string> template_caches;
  std::vector<std::string> scenes;
  std::string rgb;
  std::string intrinsics;
  std::string model;
  std::string base_camera;
  std::string belt;
  double latency_ms = 0;
  double interval_ms = 0;
  std::size_t count = 0;
  bool json = false;
};

/// A scene: its cloud and each point's pixel.
struct Frame {
  PointCloud cloud;
  std::vector<std::uint32_t> pixels;
  Intrinsics intrinsics;
};

Frame load_frame(const std::string& file, const SortOptions& o) {
  if (o.intrinsics.empty()) {
    throw Error("sort needs --intrinsics: the camera's, to find each fruit's pixels");
  }
  Frame f;
  if (lowercase_extension(file) == "png") {
    const DepthImage depth = read_depth_image(file, o.intrinsics);
    DepthCloud dc = depth_to_cloud_with_pixels(depth);
    f.cloud = std::move(dc.cloud);
    f.pixels = std::move(dc.pixels);
    f.intrinsics = depth.intrinsics;
  } else {
    f.cloud = read_cloud(file).cloud;
    f.intrinsics = read_intrinsics(o.intrinsics);
    if (f.intrinsics.width <= 0 || f.intrinsics.height <= 0) {
      throw_file_error(o.intrinsics, "states no image size, which sort needs to find pixels");
    }
    f.pixels = project_to_pixels(f.cloud, f.intrinsics);
  }
  return f;
}

Vec3 parse_velocity(const std::string& text) {
  double v[3];
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &tail) != 3 ||
      !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
    throw Error("--belt-mm-s '" + text + "' is not VX,VY,VZ (three numbers, mm/s)");
  }
  return Vec3(v[0], v[1], v[2]) * 1e-3;
}

DetectResult detect(const std::vector<const PoseTemplate*>& models, const Frame& frame,
                    const std::string& name, std::size_t count) {
  DetectParams params;
  params.count = count;
  try {
    return models.size() == 1 ? detect_objects(*models.front(), frame.cloud, params)
                              : detect_mixed(models, frame.cloud, params);
  } catch (const Error& e) {
    throw Error(name + ": " + e.what());
  }
}

void run_sort(const SortOptions& o) {
  Stopwatch total;
  if (o.scenes.empty() || o.scenes.size() > 2)
    throw Error("sort takes one --scene, or two to measure the belt");
  if (o.scenes.size() == 2 && !(o.interval_ms > 0)) {
    throw Error("two --scene frames need --frame-interval-ms (the time between them)");
  }
  if (o.scenes.size() == 2 && !o.belt.empty()) {
    throw Error("--belt-mm-s and a second --scene both give the belt: choose one");
  }
  if (!(o.latency_ms >= 0) || !std::isfinite(o.latency_ms))
    throw Error("--latency-ms must be >= 0");
  const std::optional<Mat4> T_base_camera =
      o.base_camera.empty() ? std::nullopt : std::optional<Mat4>(read_transform(o.base_camera));
  const Mat4 T_out_camera = T_base_camera.value_or(Mat4::Identity());
  const std::optional<MaturityModel> model =
      o.model.empty() ? std::nullopt : std::optional<MaturityModel>(read_maturity_model(o.model));
  // The belt, in the output frame: given, measured from two frames below, or still.
  Vec3 belt = Vec3::Zero();
  std::string belt_source = "none";
  if (!o.belt.empty()) {
    belt = parse_velocity(o.belt);
    belt_source = "given";
  }

  Stopwatch template_clock;
  const std::vector<std::unique_ptr<PoseTemplate>> owned = prepare_templates(
      o.templates, o.template_caches, TemplateParams{.fpfh = false, .solid_volume = true});
  std::vector<const PoseTemplate*> models;
  for (const auto& model : owned) models.push_back(model.get());
  // Each pick's volume is its template's, when the template is closed.
  std::vector<std::optional<double>> volumes_cm3;
  for (const auto& model : owned) {
    const std::optional<double> volume_m3 = model->solid_volume_m3();
    volumes_cm3.push_back(volume_m3 ? std::optional<double>(*volume_m3 * 1e6) : std::nullopt);
  }
  const double template_ms = template_clock.elapsed_ms();
  Stopwatch load_clock;
  const ColorImage rgb = read_color_image(o.rgb);
  const Frame frame = load_frame(o.scenes.back(), o);
  if (rgb.width != frame.intrinsics.width || rgb.height != frame.intrinsics.height) {
    throw Error(o.rgb + ": the colour image is " + std::to_string(rgb.width) + "x" +
                std::to_string(rgb.height) + " but the camera's " +
                std::to_string(frame.intrinsics.width) + "x" +
                std::to_string(frame.intrinsics.height));
  }
  const double load_ms = load_clock.elapsed_ms();
  Stopwatch detect_clock;
  const DetectResult detection = detect(models, frame, o.scenes.back(), o.count);
  const double detect_ms = detect_clock.elapsed_ms();
  Stopwatch points_clock;
  const std::vector<std::vector<std::size_t>> own =
      object_points(detection, models, frame.cloud, kOwnPointDistanceM);
  const double points_ms = points_clock.elapsed_ms();
  Stopwatch belt_clock;

  if (o.scenes.size() == 2) {
    const Frame earlier = load_frame(o.scenes.front(), o);
    const DetectResult before = detect(models, earlier, o.scenes.front(), o.count);
    std::vector<Vec3> first, second;
    for (const DetectedObject& d : before.objects) first.push_back(d.centre_camera);
    for (const DetectedObject& d : detection.objects) second.push_back(d.centre_camera);
    const double dt_s = o.interval_ms * 1e-3;
    Vec3 camera_belt;
    try {
      camera_belt = belt_velocity(first, second, dt_s, kBeltToleranceM);
    } catch (const Error& e) {
      throw Error(o.scenes.front() + " and " + o.scenes.back() + ": " + e.what());
    }
    // Refined on the fruit's own surface points of both frames (a sample of the earlier's).
    const auto surface = [](const Frame& f, const std::vector<std::vector<std::size_t>>& indices_of,
                            std::size_t stride) {
      std::vector<Vec3> points;
      for (const auto& indices : indices_of) {
        for (std::size_t k = 0; k < indices.size(); k += stride)
          points.push_back(f.cloud.points[indices[k]]);
      }
      return points;
    };
    const auto own_before = object_points(before, models, earlier.cloud, kOwnPointDistanceM);
    std::size_t before_count = 0;
    for (const auto& indices : own_before) before_count += indices.size();
    const std::size_t stride = std::max<std::size_t>(1, before_count / kRefinePoints);
    camera_belt = refine_displacement(surface(earlier, own_before, stride), surface(frame, own, 1),
                                      camera_belt * dt_s, kOwnPointDistanceM) /
                  dt_s;
    belt = T_out_camera.topLeftCorner<3, 3>() * camera_belt;
    belt_source = "measured";
  }
  const double latency_s = o.latency_ms * 1e-3;

  const double belt_ms = belt_clock.elapsed_ms();
  Stopwatch grade_clock;
  Json picks = Json::array();
  for (std::size_t k = 0; k < detection.objects.size(); ++k) {
    std::vector<std::uint32_t> pixels;
    for (std::size_t i : own[k]) {
      if (frame.pixels[i] != kNoPixel) pixels.push_back(frame.pixels[i]);
    }
    const DetectedObject& d = detection.objects[k];
    const Mat4 T = T_out_camera * d.T_camera_model;
    const Vec3 position = (T_out_camera * d.centre_camera.homogeneous()).head<3>();
    Json pick;
    pick["pick_order"] = d.pick_order;
    pick["position_mm"] = vec_json(position, kMmPerM);
    pick["position_at_pick_mm"] = vec_json(position + belt * latency_s, kMmPerM);
    pick["euler_deg"] = vec_json(euler_xyz_deg(T.topLeftCorner<3, 3>()));
    pick["template"] = o.templates[d.template_index];
    pick["volume_cm3"] =
        volumes_cm3[d.template_index] ? Json(*volumes_cm3[d.template_index]) : Json(nullptr);
    pick["pixels"] = pixels.size();
    Json maturity = nullptr;
    Json colour = nullptr;
    if (pixels.size() >= kMinGradePixels) {
      const double mm_per_px =
          d.centre_camera.z() * kMmPerM / std::sqrt(frame.intrinsics.fx * frame.intrinsics.fy);
      const FruitGrade g =
          grade_fruit(rgb, silhouette_from_pixels(rgb.width, rgb.height, pixels), -1, std::nullopt,
                      mm_per_px, model ? model->frequency : FrequencyParams{});
      colour = {{"h_deg", g.colour.standard.mean.h_deg},
                {"s", g.colour.standard.mean.s},
                {"i", g.colour.standard.mean.i}};
      if (model) {
        const MaturityPrediction p =
            predict_maturity(*model, maturity_features(g, model->with_size));
        Json probabilities;
        for (std::size_t c = 0; c < model->labels.size(); ++c)
          probabilities[model->labels[c]] = p.probabilities[c];
        maturity = {{"class", p.label}, {"probabilities", probabilities}};
      }
    }
    pick["color_hsi_standard"] = colour;
    pick["maturity"] = maturity;
    pick["bin"] = maturity.is_null() ? Json(nullptr) : maturity["class"];
    pick["fitness"] = d.fitness;
    pick["axis_ambiguity"] = {{"sigma_deg", d.axis_sigma_deg}};
    picks.push_back(std::move(pick));
  }

  const double grade_ms = grade_clock.elapsed_ms();
  if (!o.json) {
    std::printf(
        "%s: %zu fruit (%s frame), belt (%.1f, %.1f, %.1f) mm/s %s, latency %.0f ms, %.1f ms\n",
        o.scenes.back().c_str(), picks.size(), T_base_camera ? "base" : "camera",
        belt.x() * kMmPerM, belt.y() * kMmPerM, belt.z() * kMmPerM, belt_source.c_str(),
        o.latency_ms, total.elapsed_ms());
    for (const Json& p : picks) {
      const auto at = p["position_at_pick_mm"];
      std::printf("  #%d %s: pick at (%.1f, %.1f, %.1f) mm, bin %s\n", p["pick_order"].get<int>(),
                  p["template"].get<std::string>().c_str(), at[0].get<double>(),
                  at[1].get<double>(), at[2].get<double>(),
                  p["bin"].is_null() ? "-" : p["bin"].get<std::string>().c_str());
    }
    return;
  }
  Json j;
  j["frame"] = T_base_camera ? "base" : "camera";
  j["belt_mm_s"] = vec_json(belt, kMmPerM);
  j["belt_source"] = belt_source;
  j["latency_ms"] = o.latency_ms;
  j["picks"] = std::move(picks);
  j["timings_ms"] = {{"template", template_ms},    {"load", load_ms}, {"detect", detect_ms},
                     {"points", points_ms},        {"belt", belt_ms}, {"grade", grade_ms},
                     {"total", total.elapsed_ms()}};
  print_json(j);
}

}  // namespace

void register_sort(CLI::App& root) {
  const auto [cmd, o] = add_command(
      root, "sort",
      "Register, grade and list every fruit of a frame for a sorting robot (paper 001)", run_sort);
  cmd->add_option("--template", o->templates, "Template mesh; give several for mixed fruit")
      ->required();
  add_template_cache_option(*cmd, o->template_caches);
  cmd->add_option(
         "--scene", o->scenes,
         "Scene cloud (camera frame) or depth PNG; given twice, the earlier frame first: the "
         "belt is measured and the later one is graded and picked")
      ->required();
  cmd->add_option("--rgb", o->rgb, "Colour PNG aligned with the (last) scene")->required();
  cmd->add_option("--intrinsics", o->intrinsics, "The camera's intrinsics (docs/formats.md)");
  cmd->add_option("--model", o->model, "Maturity model JSON from 'fruitmesh train-maturity'");
  cmd->add_option("--T-base-camera", o->base_camera,
                  "4x4 JSON: poses and belt in the robot base frame");
  cmd->add_option("--belt-mm-s", o->belt, "VX,VY,VZ: belt velocity, mm/s, in the output frame");
  cmd->add_option("--latency-ms", o->latency_ms, "Time from capture to the grasp")
      ->capture_default_str();
  cmd->add_option("--frame-interval-ms", o->interval_ms, "Time between two --scene frames");
  cmd->add_option("--count", o->count, "Fruit expected (0 = as many as are found)");
  add_json_flag(*cmd, o->json);
}

}  // namespace fruitmesh::cli
