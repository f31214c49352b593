// fruitmesh grade RGB.png: paper 001's grading of a fruit (or every fruit) of a colour view,
// and fruitmesh train-maturity MANIFEST.csv: the maturity classifier grade applies.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "fruitmesh/core/dataset.hpp"
#include "fruitmesh/core/depth_image.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/grade/stages.hpp"
#include "fruitmesh/grade/view.hpp"

namespace fruitmesh::cli {
namespace {

/// What grade and train-maturity read of one view.
struct ViewFiles {
  std::string rgb;
  std::string depth;
  std::string intrinsics;
  std::string mask;
  std::optional<int> label;
  std::string threshold = "210";
  std::optional<double> mm_per_px;
};

GradeInput load_view(const ViewFiles& v) {
  GradeInput in;
  in.rgb = read_color_image(v.rgb);
  if (!v.depth.empty()) {
    if (v.intrinsics.empty()) throw Error(v.depth + ": a depth PNG needs --intrinsics FILE");
    in.depth = read_depth_image(v.depth, v.intrinsics);
    if (v.mm_per_px) throw Error("--mm-per-px goes without --depth (the depth gives the scale)");
  } else if (!v.intrinsics.empty()) {
    throw Error("--intrinsics goes with --depth");
  }
  if (!v.mask.empty()) {
    in.mask = read_label_image(v.mask);
  } else if (v.label) {
    throw Error("--label goes with --mask");
  }
  in.label = v.label;
  in.threshold = threshold_from_name(v.threshold);
  if (v.mm_per_px && !(*v.mm_per_px > 0 && std::isfinite(*v.mm_per_px))) {
    throw Error("--mm-per-px must be a positive number");
  }
  in.mm_per_px = v.mm_per_px;
  return in;
}

Json hsi_json(const ColourStats& c) {
  return {{"h_deg", c.mean.h_deg},
          {"s", c.mean.s},
          {"i", c.mean.i},
          {"median", {{"h_deg", c.median.h_deg}, {"s", c.median.s}, {"i", c.median.i}}},
          {"hue_histogram", c.hue_histogram}};
}

Json optional_json(const std::optional<double>& v, double factor = 1.0) {
  return v ? Json(*v * factor) : Json(nullptr);
}

Json shape_json(const std::optional<ShapeFeatures>& s) {
  if (!s) return nullptr;
  return {{"x_mm", s->x_m * 1e3},
          {"y_mm", s->y_m * 1e3},
          {"z_mm", s->z_m * 1e3},
          {"zj_a_mm", s->zj_a_m * 1e3},
          {"zj_e_mm", s->zj_e_m * 1e3},
          {"zj_f_mm", s->zj_f_m * 1e3},
          {"surface_mm2", s->surface_m2 * 1e6},
          {"ellipsoid_volume_cm3", s->ellipsoid_volume_m3 * 1e6},
          {"sphericity", s->sphericity},
          {"mesh_area_mm2", optional_json(s->mesh_area_m2, 1e6)},
          {"mesh_volume_cm3", optional_json(s->mesh_volume_m3, 1e6)}};
}

Json image_json(const FruitGrade& g) {
  const ImageFeatures& f = g.image;
  const bool scaled = g.mm_per_px.has_value();
  const double mm = g.mm_per_px.value_or(0.0);
  const double cm3_per_px3 = mm * mm * mm * 1e-3;
  return {{"threshold", g.threshold >= 0 ? Json(g.threshold) : Json(nullptr)},
          {"area_px", f.area_px},
          {"length_px", f.length_px},
          {"width_px", f.width_px},
          {"bbox_px", {f.bbox[0], f.bbox[1], f.bbox[2], f.bbox[3]}},
          {"mm_per_px", optional_json(g.mm_per_px)},
          {"disk_volume_cm3", scaled ? Json(f.disk_volume_px3 * cm3_per_px3) : Json(nullptr)},
          {"roundness", f.roundness},
          {"volume_cm3", scaled ? Json(f.volume_px3 * cm3_per_px3) : Json(nullptr)}};
}

Json maturity_json(const std::optional<MaturityModel>& model, const FruitGrade& g) {
  if (!model) return nullptr;
  const MaturityPrediction p = predict_maturity(*model, maturity_features(g, model->with_size));
  Json probabilities;
  for (std::size_t k = 0; k < model->labels.size(); ++k)
    probabilities[model->labels[k]] = p.probabilities[k];
  return {{"class", p.label}, {"probabilities", probabilities}};
}

Json fruit_json(const GradedFruit& f, const std::optional<MaturityModel>& model) {
  Json j;
  j["shape"] = shape_json(f.grade.shape);
  j["image"] = image_json(f.grade);
  j["color"] = {{"hsi_geometric", hsi_json(f.grade.colour.geometric)},
                {"hsi_standard", hsi_json(f.grade.colour.standard)}};
  j["maturity"] = maturity_json(model, f.grade);
  j["volume_cm3"] = optional_json(f.volume_3d_cm3);
  j["centroid_m"] =
      f.centroid_camera
          ? Json::array({f.centroid_camera->x(), f.centroid_camera->y(), f.centroid_camera->z()})
          : Json(nullptr);
  return j;
}

void print_fruit_text(const std::string& name, const GradedFruit& f, const Json& j) {
  const FruitGrade& g = f.grade;
  std::printf("%s: %.0f px, %.1f x %.1f px, roundness %.3f", name.c_str(), g.image.area_px,
              g.image.length_px, g.image.width_px, g.image.roundness);
  if (!j["image"]["volume_cm3"].is_null()) {
    std::printf(", image volume %.2f cm^3 (disks %.2f)", j["image"]["volume_cm3"].get<double>(),
                j["image"]["disk_volume_cm3"].get<double>());
  }
  std::printf("\n");
  if (g.shape) {
    std::printf("  shape %.1f x %.1f x %.1f mm, sphericity %.3f, ellipsoid %.2f cm^3",
                g.shape->x_m * 1e3, g.shape->y_m * 1e3, g.shape->z_m * 1e3, g.shape->sphericity,
                g.shape->ellipsoid_volume_m3 * 1e6);
    if (f.volume_3d_cm3) std::printf(", 3-D volume %.2f cm^3", *f.volume_3d_cm3);
    std::printf("\n");
  }
  std::printf("  HSI geometric %.1f deg / %.3f / %.3f, standard %.1f deg / %.3f / %.3f\n",
              g.colour.geometric.mean.h_deg, g.colour.geometric.mean.s, g.colour.geometric.mean.i,
              g.colour.standard.mean.h_deg, g.colour.standard.mean.s, g.colour.standard.mean.i);
  if (!j["maturity"].is_null()) {
    std::printf(
        "  maturity %s (%.2f)\n", j["maturity"]["class"].get<std::string>().c_str(),
        j["maturity"]["probabilities"][j["maturity"]["class"].get<std::string>()].get<double>());
  }
}

struct GradeOptions {
  ViewFiles view;
  PipelineOptions pipeline;
  std::string model;
  std::string stages_out;
  bool all = false;
  bool json = false;
};

/// DIR/STAGE.png for one fruit, DIR/STAGE_ID.png for each of several.
void write_stages(const std::string& dir, const ColorImage& rgb, const FruitGrade& g,
                  const std::string& suffix) {
  std::error_code failed;
  std::filesystem::create_directories(dir, failed);
  if (failed) throw_file_error(dir, "cannot create the folder: " + failed.message());
  for (const auto& [name, png] : stage_images(rgb, g.silhouette, g.threshold)) {
    write_file_atomically(std::filesystem::path(dir) / (name + suffix + ".png"), encode_png(png));
  }
}

void run_grade(const GradeOptions& o) {
  Stopwatch total;
  const std::optional<MaturityModel> model =
      o.model.empty() ? std::nullopt : std::optional<MaturityModel>(read_maturity_model(o.model));
  if (o.all && o.view.label) throw Error("--all grades every fruit: it takes no --label");
  if (o.all && !o.view.depth.empty() && !o.view.mask.empty()) {
    throw Error("--all with --depth grades every object the depth shows: it takes no --mask");
  }
  GradeInput in = load_view(o.view);
  if (model) in.frequency = model->frequency;
  std::vector<GradedFruit> fruits;
  try {
    if (o.all) {
      fruits = grade_view_all(in, estimate_params(o.pipeline));
    } else {
      fruits.push_back(grade_view(in, estimate_params(o.pipeline)));
    }
  } catch (const Error& e) {
    throw Error(o.view.rgb + ": " + e.what());
  }
  // Every fruit's figures (the maturity model may still refuse one) before any file is written.
  std::vector<Json> graded;
  for (const GradedFruit& f : fruits) graded.push_back(fruit_json(f, model));
  for (std::size_t id = 0; !o.stages_out.empty() && id < fruits.size(); ++id) {
    write_stages(o.stages_out, in.rgb, fruits[id].grade, o.all ? "_" + std::to_string(id) : "");
  }
  if (o.all) {
    Json list = Json::array();
    for (std::size_t id = 0; id < fruits.size(); ++id) {
      Json& j = graded[id];
      j["id"] = id;
      if (fruits[id].label != 0) j["label"] = fruits[id].label;
      if (!o.json) print_fruit_text(o.view.rgb + " #" + std::to_string(id), fruits[id], j);
      list.push_back(std::move(j));
    }
    if (o.json) print_json({{"fruits", list}, {"timings_ms", {{"total", total.elapsed_ms()}}}});
    return;
  }
  Json j = std::move(graded.front());
  if (!o.json) {
    print_fruit_text(o.view.rgb, fruits.front(), j);
    return;
  }
  j["timings_ms"] = {{"total", total.elapsed_ms()}};
  print_json(j);
}

void add_view_options(CLI::App& cmd, ViewFiles& v) {
  cmd.add_option("--depth", v.depth, "16-bit depth PNG aligned with the RGB image");
  cmd.add_option("--intrinsics", v.intrinsics, "Intrinsics of the depth PNG (docs/formats.md)");
  cmd.add_option("--mask", v.mask, "Instance label PNG (8 or 16 bit) of the image's size");
  cmd.add_option("--label", v.label, "With --mask: the fruit's label (default: any non-zero)");
  cmd.add_option("--threshold", v.threshold,
                 "Grey level 0-255 (the paper's 210) or 'otsu', when no depth or mask frames the "
                 "fruit")
      ->capture_default_str();
  cmd.add_option("--mm-per-px", v.mm_per_px, "Image scale at the fruit, without depth");
}

struct TrainOptions {
  std::string manifest;
  std::string out;
  std::string classifier = "rf";
  int folds = 5;
  std::string threshold = "210";
  bool json = false;
};

/// A manifest column's value, or empty when the table has no such column.
std::string field(const CsvTable& t, const std::vector<std::string>& row, const char* name) {
  const int c = t.column(name);
  return c < 0 ? std::string() : row[static_cast<std::size_t>(c)];
}

void run_train(const TrainOptions& o) {
  const MaturityClassifier classifier = maturity_classifier_from_name(o.classifier);
  if (o.folds < 2) throw Error("--folds must be at least 2");
  const CsvTable table = read_csv(o.manifest);
  if (table.column("file") < 0 || table.column("maturity") < 0) {
    throw Error(o.manifest + ": a maturity manifest needs the columns file and maturity");
  }
  const std::filesystem::path folder = std::filesystem::path(o.manifest).parent_path();
  const auto resolve = [&](const std::string& f) { return f.empty() ? f : (folder / f).string(); };
  std::vector<GradedFruit> graded;
  std::vector<std::string> labels, groups;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const auto& row = table.rows[r];
    const std::string where = o.manifest + " row " + std::to_string(r + 2);
    ViewFiles v;
    v.rgb = resolve(field(table, row, "file"));
    v.depth = resolve(field(table, row, "depth"));
    v.intrinsics = resolve(field(table, row, "intrinsics"));
    if (!v.depth.empty() && v.intrinsics.empty()) {
      v.intrinsics = std::filesystem::path(v.depth).replace_extension(".json").string();
    }
    v.mask = resolve(field(table, row, "mask"));
    if (const std::string l = field(table, row, "label"); !l.empty()) {
      v.label = static_cast<int>(parse_count_field(l, where + " label", 65535));
    }
    v.threshold = o.threshold;
    const std::string maturity = field(table, row, "maturity");
    if (maturity.empty()) throw Error(where + ": no maturity");
    try {
      const GradeInput in = load_view(v);
      graded.push_back(grade_view(in));
    } catch (const Error& e) {
      throw Error(where + ": " + e.what());
    }
    labels.push_back(maturity);
    groups.push_back(field(table, row, "fruit_id"));
  }
  if (graded.empty()) throw Error(o.manifest + ": no samples");
  // Size enters the features only when every sample has a scale, so that the model applies
  // to every view like the ones it was trained on.
  bool with_size = true;
  for (const GradedFruit& g : graded) with_size = with_size && g.grade.mm_per_px.has_value();
  std::vector<std::vector<double>> x;
  for (const GradedFruit& g : graded) x.push_back(maturity_features(g.grade, with_size));
  const CrossValidation cv = cross_validate_maturity(x, labels, groups, classifier, o.folds);
  MaturityModel model = train_maturity(x, labels, classifier);
  model.with_size = with_size;
  model.feature_names = maturity_feature_names(model.frequency, with_size);
  write_maturity_model(o.out, model);

  if (!o.json) {
    std::printf(
        "%s: %zu samples, %zu labels, %s, %d-fold cross-validation (by fruit_id when given)\n",
        o.manifest.c_str(), x.size(), cv.labels.size(), o.classifier.c_str(), cv.folds);
    std::printf("  overall accuracy %.4f\n", cv.overall_accuracy);
    for (std::size_t t = 0; t < cv.labels.size(); ++t) {
      std::printf("  %-12s %.4f  [", cv.labels[t].c_str(), cv.per_class_accuracy[t]);
      for (std::size_t p = 0; p < cv.labels.size(); ++p)
        std::printf("%s%d", p ? " " : "", cv.confusion[t][p]);
      std::printf("]\n");
    }
    std::printf("  model: %s\n", o.out.c_str());
    return;
  }
  Json per_class;
  for (std::size_t t = 0; t < cv.labels.size(); ++t)
    per_class[cv.labels[t]] = cv.per_class_accuracy[t];
  print_json({{"samples", x.size()},
              {"classifier", o.classifier},
              {"folds", cv.folds},
              {"with_size", with_size},
              {"labels", cv.labels},
              {"overall_accuracy", cv.overall_accuracy},
              {"per_class_accuracy", per_class},
              {"confusion", cv.confusion},
              {"model", o.out}});
}

}  // namespace

void register_grade(CLI::App& root) {
  const auto [cmd, o] = add_command(
      root, "grade",
      "Shape, image volume, colour and maturity of a fruit in a colour view (paper 001)",
      run_grade);
  cmd->add_option("RGB", o->view.rgb, "Colour PNG")->required();
  add_view_options(*cmd, o->view);
  cmd->add_option("--model", o->model, "Maturity model JSON from 'fruitmesh train-maturity'");
  cmd->add_flag("--all", o->all, "Grade every fruit (with --depth or --mask; JSON 'fruits')");
  add_pipeline_options(*cmd, o->pipeline);
  cmd->add_option("--stages-out", o->stages_out,
                  "Folder for pictures of the stages: threshold, contour, hue, saturation, "
                  "intensity (PNG)");
  add_json_flag(*cmd, o->json);
}

void register_train_maturity(CLI::App& root) {
  const auto [cmd, o] =
      add_command(root, "train-maturity",
                  "Fit a maturity classifier on graded views and cross-validate it", run_train);
  cmd->add_option("MANIFEST", o->manifest,
                  "CSV: file (colour PNG), maturity; optional depth, intrinsics, mask, label, "
                  "fruit_id (views of one fruit stay in one fold)")
      ->required();
  cmd->add_option("--out", o->out, "Model JSON to write")->required();
  cmd->add_option("--classifier", o->classifier, "svm, rf or knn")->capture_default_str();
  cmd->add_option("--folds", o->folds, "Cross-validation folds")->capture_default_str();
  cmd->add_option("--threshold", o->threshold, "As grade's, for rows with neither depth nor mask")
      ->capture_default_str();
  add_json_flag(*cmd, o->json);
}

}  // namespace fruitmesh::cli
