// The fruitmesh Python module, second part: register (poses in a pile), scan (the virtual
// rig's dataset writer) and grade (paper 001's grading of a colour view).

#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "arrays.hpp"
#include "fruitmesh/grade/view.hpp"
#include "fruitmesh/register/pile.hpp"
#include "fruitmesh/rig/dataset.hpp"

namespace fruitmesh::python {
namespace {

constexpr double kMm = 1e3;

// ---- register --------------------------------------------------------------------------------

DetectMethod detect_method_from_name(const std::string& name) {
  if (name == "ppf") return DetectMethod::kPointPairVoting;
  if (name == "fpfh-ransac") return DetectMethod::kFpfhRansac;
  if (name == "fpfh-clique") return DetectMethod::kFpfhMaxClique;
  throw Error("register: method must be 'ppf', 'fpfh-ransac' or 'fpfh-clique', got '" + name + "'");
}

/// One object as `fruitmesh register --json` has it (camera frame; no template file name).
py::dict object_dict(const DetectedObject& d) {
  py::dict o;
  o["T_camera_model"] = mat4_array(d.T_camera_model);
  o["position_mm"] = vec3_array(d.centre_camera, kMm);
  o["euler_deg"] = vec3_array(euler_xyz_deg(d.T_camera_model.topLeftCorner<3, 3>()));
  o["fitness"] = d.fitness;
  o["rmse_mm"] = d.rmse_m * kMm;
  o["pick_order"] = d.pick_order;
  o["surface_centroid_mm"] = vec3_array(d.surface_centroid_camera, kMm);
  o["height_mm"] = d.height_m * kMm;
  o["visible_fraction"] = d.visible_fraction;
  o["points"] = d.points;
  py::dict ambiguity;
  ambiguity["sigma_deg"] = d.axis_sigma_deg;
  ambiguity["constraint"] = d.axis_constraint;
  o["axis_ambiguity"] = ambiguity;
  o["score"] = d.spin_weight;
  py::list alternatives;
  for (const PoseAlternative& a : d.alternatives) {
    py::dict alternative;
    alternative["T_camera_model"] = mat4_array(a.T_camera_model);
    alternative["score"] = a.weight;
    alternatives.append(alternative);
  }
  o["alternatives"] = alternatives;
  o["support"] = d.on_table ? "table" : "other";
  o["clearance_mm"] = d.clearance_m * kMm;
  py::dict icp;
  icp["iterations"] = d.icp_iterations;
  icp["converged"] = d.converged;
  o["icp"] = icp;
  o["cluster"] = d.cluster;
  return o;
}

py::list py_register(const ArrayLike& template_vertices, const ArrayLike& template_faces,
                     const ArrayLike& scene_points, std::size_t count, const std::string& method) {
  const Mesh mesh = mesh_from(template_vertices.object, template_faces.object, "template");
  PointCloud scene;
  scene.points = points_from(scene_points.object, "scene_points");
  DetectParams params;
  params.count = count;
  params.method = detect_method_from_name(method);
  TemplateParams template_params;
  template_params.fpfh = params.method != DetectMethod::kPointPairVoting;
  DetectResult result;
  {
    py::gil_scoped_release release;
    const PoseTemplate model(mesh, template_params);
    result = detect_objects(model, scene, params);
  }
  py::list objects;
  for (const DetectedObject& d : result.objects) objects.append(object_dict(d));
  return objects;
}

// ---- scan ------------------------------------------------------------------------------------

/// The command line's fruit ids: fruit01, fruit02, ... (three or four digits for 100 or 1000
/// fruit and more), so the folder is laid out as `fruitmesh scan` lays it out.
std::string fruit_id(std::size_t index, std::size_t count) {
  const int width = count >= 1000 ? 4 : count >= 100 ? 3 : 2;
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "fruit%0*zu", width, index + 1);
  return buffer;
}

py::dict view_dict(const rig::ScanView& v) {
  py::dict d;
  d["file"] = v.file;
  d["fruit_id"] = v.fruit_id;
  d["mass_g"] = v.mass_g;
  d["volume_cm3"] = v.volume_cm3;
  d["height_m"] = v.height_m;
  d["roll_deg"] = v.roll_deg;
  d["T_camera_world"] = mat4_array(v.T_camera_world);
  py::list objects;
  for (const rig::ViewObject& o : v.objects) {
    py::dict object;
    object["mesh"] = o.mesh;
    object["T_camera_model"] = mat4_array(o.T_camera_model);
    objects.append(object);
  }
  d["objects"] = objects;
  d["points"] = v.points;
  d["fruit_points"] = v.fruit_points;
  d["noise_model"] = v.noise_model;
  d["noise_scale"] = v.noise_scale;
  d["tilt_deg"] = v.tilt_deg;
  return d;
}

py::dict py_scan(const py::list& meshes, const std::filesystem::path& out,
                 const std::vector<double>& heights, const std::vector<double>& rolls,
                 const std::string& noise, double noise_scale, std::uint64_t seed, int pile,
                 int scenes, double density, int threads) {
  if (meshes.empty()) throw Error("scan: no meshes");
  if (pile < 0) throw Error("scan: pile must be at least 0");
  if (scenes < 1) throw Error("scan: scenes must be at least 1");
  if (scenes != 1 && pile == 0) throw Error("scan: scenes goes with pile > 0");
  if (threads < 1) throw Error("scan: threads must be at least 1");
  if (!(density > 0 && std::isfinite(density))) {
    throw Error("scan: density must be a positive number of g/cm^3");
  }
  if (!(noise_scale >= 0 && std::isfinite(noise_scale))) {
    throw Error("scan: noise_scale must be a non-negative number");
  }
  rig::ScanParams params;
  params.heights_m = heights;
  params.rolls_deg = rolls;
  params.noise = rig::noise_preset(rig::parse_noise_model(noise));
  params.noise.scale = noise_scale;
  params.seed = seed;
  params.render.threads = threads;
  params.pile_copies = pile;
  params.pile_scenes = scenes;

  std::vector<rig::DatasetFruit> fruits;
  for (std::size_t k = 0; k < meshes.size(); ++k) {
    const py::handle item = meshes[k];
    rig::FruitModel model;
    std::string source;
    if (py::isinstance<py::tuple>(item) || py::isinstance<py::list>(item)) {
      const py::sequence pair = py::reinterpret_borrow<py::sequence>(item);
      if (pair.size() != 2)
        throw Error("scan: mesh " + std::to_string(k) + ": expected (vertices, faces)");
      source = "array " + std::to_string(k);
      model.mesh = mesh_from(pair[0], pair[1], source);
    } else {
      const auto path = item.cast<std::filesystem::path>();
      source = path.string();
      model = rig::load_fruit_model(path);
    }
    fruits.push_back({fruit_id(k, meshes.size()), source,
                      std::make_shared<const rig::FruitModel>(std::move(model)), density});
  }
  rig::ScanResult result;
  double total_ms = 0;
  {
    py::gil_scoped_release release;
    const Stopwatch clock;
    result = rig::write_scan(fruits, out, params);
    total_ms = clock.elapsed_ms();
  }
  py::dict d;
  d["out"] = out.string();
  py::list views;
  for (const rig::ScanView& v : result.views) views.append(view_dict(v));
  d["views"] = views;
  d["fruits"] = fruits.size();
  d["noise"] = noise;
  d["bytes"] = result.bytes_written;
  d["manifest"] = (out / "manifest.csv").string();
  d["poses"] = (out / "poses.json").string();
  py::dict timings;
  timings["render"] = result.render_ms;
  timings["noise"] = result.noise_ms;
  timings["write"] = result.write_ms;
  timings["pile"] = result.pile_ms;
  timings["total"] = total_ms;
  d["timings_ms"] = timings;
  return d;
}

// ---- grade -----------------------------------------------------------------------------------

ColorImage color_from(const py::handle& object) {
  const auto a = py::array_t<std::uint8_t, py::array::c_style>::ensure(
      checked_array(object, "rgb", "u", {-1, -1, 3}, "an (H, W, 3) uint8 array"));
  if (!a || a.itemsize() != 1) throw Error("rgb: expected a uint8 array");
  ColorImage image;
  image.height = static_cast<int>(a.shape(0));
  image.width = static_cast<int>(a.shape(1));
  image.pixels.resize(static_cast<std::size_t>(image.width) * image.height);
  std::memcpy(image.pixels.data(), a.data(), image.pixels.size() * sizeof(Rgb8));
  return image;
}

LabelImage labels_from(const py::handle& object) {
  const py::array checked =
      checked_array(object, "mask", "u", {-1, -1}, "an (H, W) uint8 or uint16 label array");
  if (checked.itemsize() > 2) throw Error("mask: expected uint8 or uint16 labels");
  const auto a =
      py::array_t<std::uint16_t, py::array::c_style | py::array::forcecast>::ensure(checked);
  LabelImage labels;
  labels.height = static_cast<int>(a.shape(0));
  labels.width = static_cast<int>(a.shape(1));
  labels.labels.assign(a.data(), a.data() + a.size());
  return labels;
}

py::object scaled(const std::optional<double>& v, double factor) {
  return v ? py::object(py::float_(*v * factor)) : py::object(py::none());
}

py::dict hsi_dict(const ColourStats& c) {
  py::dict d, median;
  d["h_deg"] = c.mean.h_deg;
  d["s"] = c.mean.s;
  d["i"] = c.mean.i;
  median["h_deg"] = c.median.h_deg;
  median["s"] = c.median.s;
  median["i"] = c.median.i;
  d["median"] = median;
  d["hue_histogram"] = c.hue_histogram;
  return d;
}

py::object shape_dict(const std::optional<ShapeFeatures>& s) {
  if (!s) return py::none();
  py::dict d;
  d["x_mm"] = s->x_m * 1e3;
  d["y_mm"] = s->y_m * 1e3;
  d["z_mm"] = s->z_m * 1e3;
  d["zj_a_mm"] = s->zj_a_m * 1e3;
  d["zj_e_mm"] = s->zj_e_m * 1e3;
  d["zj_f_mm"] = s->zj_f_m * 1e3;
  d["surface_mm2"] = s->surface_m2 * 1e6;
  d["ellipsoid_volume_cm3"] = s->ellipsoid_volume_m3 * 1e6;
  d["sphericity"] = s->sphericity;
  d["mesh_area_mm2"] = scaled(s->mesh_area_m2, 1e6);
  d["mesh_volume_cm3"] = scaled(s->mesh_volume_m3, 1e6);
  return d;
}

py::dict image_dict(const FruitGrade& g) {
  const ImageFeatures& f = g.image;
  // px^3 to cm^3 at the image's scale, when it has one.
  const bool has_scale = g.mm_per_px.has_value();
  const double mm = g.mm_per_px.value_or(0.0);
  const double cm3_per_px3 = mm * mm * mm * 1e-3;
  py::dict d;
  d["threshold"] = g.threshold >= 0 ? py::object(py::int_(g.threshold)) : py::object(py::none());
  d["area_px"] = f.area_px;
  d["length_px"] = f.length_px;
  d["width_px"] = f.width_px;
  d["bbox_px"] = std::vector<int>(f.bbox, f.bbox + 4);
  d["mm_per_px"] = g.mm_per_px;
  d["disk_volume_cm3"] =
      has_scale ? py::object(py::float_(f.disk_volume_px3 * cm3_per_px3)) : py::object(py::none());
  d["roundness"] = f.roundness;
  d["volume_cm3"] =
      has_scale ? py::object(py::float_(f.volume_px3 * cm3_per_px3)) : py::object(py::none());
  return d;
}

py::object maturity_dict(const std::optional<MaturityModel>& model, const FruitGrade& g) {
  if (!model) return py::none();
  const MaturityPrediction p = predict_maturity(*model, maturity_features(g, model->with_size));
  py::dict d, probabilities;
  d["class"] = p.label;
  for (std::size_t k = 0; k < model->labels.size(); ++k) {
    probabilities[py::str(model->labels[k])] = p.probabilities[k];
  }
  d["probabilities"] = probabilities;
  return d;
}

py::dict py_grade(const ArrayLike& rgb, const std::optional<ArrayLike>& depth,
                  const std::optional<IntrinsicsArg>& intrinsics,
                  const std::optional<ArrayLike>& mask, std::optional<int> label,
                  const std::string& threshold, std::optional<double> mm_per_px,
                  const std::optional<std::filesystem::path>& model, const std::string& method,
                  const std::string& support, double sor_alpha, double veil_deg,
                  std::size_t smoothing_k) {
  const EstimateParams params =
      PipelineArgs{method, support, sor_alpha, veil_deg, smoothing_k}.params();
  const std::optional<MaturityModel> maturity =
      model ? std::optional<MaturityModel>(read_maturity_model(*model)) : std::nullopt;
  GradeInput in;
  in.rgb = color_from(rgb.object);
  if (depth) {
    if (!intrinsics) throw Error("grade: depth needs intrinsics");
    if (mm_per_px) throw Error("grade: mm_per_px goes without depth (the depth gives the scale)");
    in.depth = depth_from(depth->object, intrinsics_from(*intrinsics));
  } else if (intrinsics) {
    throw Error("grade: intrinsics go with depth");
  }
  if (mask) {
    in.mask = labels_from(mask->object);
  } else if (label) {
    throw Error("grade: label goes with mask");
  }
  in.label = label;
  in.threshold = threshold_from_name(threshold);
  if (mm_per_px && !(*mm_per_px > 0 && std::isfinite(*mm_per_px))) {
    throw Error("grade: mm_per_px must be a positive number");
  }
  in.mm_per_px = mm_per_px;
  if (maturity) in.frequency = maturity->frequency;
  GradedFruit fruit;
  double total_ms = 0;
  {
    py::gil_scoped_release release;
    const Stopwatch clock;
    fruit = grade_view(in, params);
    total_ms = clock.elapsed_ms();
  }
  py::dict d;
  d["shape"] = shape_dict(fruit.grade.shape);
  d["image"] = image_dict(fruit.grade);
  py::dict color;
  color["hsi_geometric"] = hsi_dict(fruit.grade.colour.geometric);
  color["hsi_standard"] = hsi_dict(fruit.grade.colour.standard);
  d["color"] = color;
  d["maturity"] = maturity_dict(maturity, fruit.grade);
  d["volume_cm3"] = fruit.volume_3d_cm3;
  d["centroid_m"] = fruit.centroid_camera ? py::object(vec3_list(*fruit.centroid_camera))
                                          : py::object(py::none());
  py::dict timings;
  timings["total"] = total_ms;
  d["timings_ms"] = timings;
  return d;
}

}  // namespace

void bind_scenes(py::module_& m) {
  m.def("register", &py_register, py::arg("template_vertices"), py::arg("template_faces"),
        py::arg("scene_points"), py::arg("count") = 0, py::arg("method") = "ppf",
        R"(Every instance of a template mesh in a camera-frame cloud of a pile on a table.

The chain of `fruitmesh register` with one template (fruitmesh::detect_objects): plane,
clusters, pose hypotheses, trimmed ICP, the spin about the long axis, the pick order.
template_vertices, template_faces: the template mesh, metres (as read_mesh returns it).
scene_points: (N, 3) camera frame, metres. count: objects to find (0: as many as are found).
method: 'ppf' (point-pair voting, default), 'fpfh-ransac' or 'fpfh-clique'.
Returns a list of dicts in pick order, with the keys of `register --json`'s objects:
T_camera_model (4, 4), position_mm (3,), euler_deg (3,) (R = Rz Ry Rx), fitness, rmse_mm,
pick_order, surface_centroid_mm, height_mm, visible_fraction, points, axis_ambiguity,
score, alternatives, support, clearance_mm, icp, cluster. For poses in a robot's base frame,
multiply by T_base_camera in numpy. Raises fruitmesh.Error for an empty scene, no table plane
or a degenerate template. Releases the GIL while it runs.)");

  m.def("scan", &py_scan, py::arg("meshes"), py::arg("out"),
        py::arg("heights") = rig::ScanParams{}.heights_m,
        py::arg("rolls") = rig::ScanParams{}.rolls_deg, py::arg("noise") = "sr300",
        py::arg("noise_scale") = 1.0, py::arg("seed") = rig::ScanParams{}.seed, py::arg("pile") = 0,
        py::arg("scenes") = 1, py::arg("density") = rig::kStrawberryDensityGCm3,
        py::arg("threads") = 1,
        R"(The virtual RGB-D rig: writes a dataset folder as `fruitmesh scan MESH... --out DIR`.

This binds the dataset writer (fruitmesh::rig::write_scan) with its main settings; the rig has
no one-view call that returns images in memory, so the views are files (read them back with
read_cloud, read_depth, read_image, read_labels). The same arguments as the command line give
the same folder, byte for byte.
meshes: a list of closed meshes, each a file (str or path; OBJ textures are used) or a
  (vertices, faces) pair; they are fruit01, fruit02, ...
out: the folder. heights: camera heights above the table, m. rolls: camera rolls, degrees.
noise: 'sr300', 'd435', 'tof', 'gauss' or 'none'; noise_scale multiplies its axial sigma.
seed: seeds poses, noise and piles. pile: 0, one fruit per view (paper 000's views); N > 0,
  piles of N copies of every fruit, `scenes` of them, one view each (first height and roll).
density: g/cm^3, for the true masses. threads: rendering threads.
Returns a dict: out, views (each file, fruit_id, mass_g, volume_cm3, height_m, roll_deg,
T_camera_world, objects, points, fruit_points, noise_model, noise_scale, tilt_deg), fruits,
noise, bytes, manifest, poses, timings_ms. Raises fruitmesh.Error before writing anything for
bad input. Releases the GIL while it renders.)");

  m.def("grade", &py_grade, py::arg("rgb"), py::arg("depth") = py::none(),
        py::arg("intrinsics") = py::none(), py::arg("mask") = py::none(),
        py::arg("label") = py::none(), py::arg("threshold") = "210",
        py::arg("mm_per_px") = py::none(), py::arg("model") = py::none(), FRUITMESH_PIPELINE_ARGS,
        R"(Paper 001's grading of the fruit in a colour view, as `fruitmesh grade --json`.

rgb: (H, W, 3) uint8. The fruit's pixels come from depth ((H, W) uint16 with its intrinsics, a
file or dict: the object estimate() would pick, inside the mask when one is given), else from
mask ((H, W) uint8 or uint16 instance labels, the pixels of `label`, any non-zero without it),
else from the grey threshold ('210', the paper's, any level 0-255, or 'otsu').
mm_per_px: the image's scale without depth. model: a maturity model JSON from
`fruitmesh train-maturity`. method, support, sor_alpha, veil_deg, smoothing_k: estimate()'s,
for the chain that runs with depth.
Returns a dict: shape (None without depth), image, color {hsi_geometric, hsi_standard},
maturity (None without a model), volume_cm3 (the 3-D chain's, None without depth),
centroid_m, timings_ms. Raises fruitmesh.Error for sizes that disagree or no fruit. Releases
the GIL while it runs.)");
}

}  // namespace fruitmesh::python
