// The fruitmesh Python module: files, estimate, reconstruct and audit (scenes.cpp has register,
// scan and grade). docs/python.md shows every function at work.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "arrays.hpp"
#include "fruitmesh/core/cloud_io.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/volume/audit.hpp"
#include "fruitmesh/weight/models.hpp"

namespace fruitmesh::python {
namespace {

constexpr double kCubicMetresToCm3 = 1e6;

// ---- files -------------------------------------------------------------------------------

py::array py_read_cloud(const std::filesystem::path& path) {
  return points_array(read_cloud(path).cloud.points);
}

py::tuple py_read_mesh(const std::filesystem::path& path) {
  return mesh_arrays(read_mesh(path).mesh);
}

py::array py_read_image(const std::filesystem::path& path) {
  auto image = std::make_unique<ColorImage>(read_color_image(path));
  const ColorImage& ref = *image;
  const py::capsule base = owner_of(std::move(image));
  return view(ref.pixels.empty() ? nullptr : &ref.pixels.front().r, {ref.height, ref.width, 3},
              base);
}

py::array py_read_labels(const std::filesystem::path& path) {
  auto labels = std::make_unique<LabelImage>(read_label_image(path));
  const LabelImage& ref = *labels;
  const py::capsule base = owner_of(std::move(labels));
  return view(ref.labels.data(), {ref.height, ref.width}, base);
}

py::array depth_array(DepthImage depth) {
  auto owned = std::make_unique<DepthImage>(std::move(depth));
  const DepthImage& ref = *owned;
  const py::capsule base = owner_of(std::move(owned));
  return view(ref.pixels.data(), {ref.intrinsics.height, ref.intrinsics.width}, base);
}

py::array py_read_depth(const std::filesystem::path& png, const IntrinsicsArg& intrinsics) {
  const Intrinsics in = intrinsics_from(intrinsics);
  const MappedFile file(png);
  return depth_array(decode_depth_png(file.bytes(), in, png.string()));
}

py::array py_depth_to_points(const ArrayLike& depth, const IntrinsicsArg& intrinsics) {
  const DepthImage image = depth_from(depth.object, intrinsics_from(intrinsics));
  return points_array(depth_to_cloud(image).points);
}

// ---- estimate and reconstruct ----------------------------------------------------------------

/// estimate()'s result: the library's, what was asked, and the weight.
struct Estimate {
  EstimateResult result;
  std::string method;  ///< as asked (method_used says what ran)
  std::optional<double> weight_g;
  std::optional<std::string> model;  ///< the weight model's kind
  double total_ms = 0;
};

/// reconstruct()'s result.
struct Reconstruction {
  EstimateResult result;
  std::string method, complete;
  double total_ms = 0;
};

py::dict points_dict(const SegmentCounts& points) {
  py::dict d;
  d["input"] = points.input;
  d["plane"] = points.plane;
  d["fruit"] = points.fruit;
  return d;
}

const char* support_name(const EstimateResult& r) { return r.on_table ? "table" : "none"; }

py::object z_plane(const EstimateResult& r) {
  return r.on_table ? py::object(py::float_(r.z_plane_m)) : py::object(py::none());
}

py::dict completion_dict(const EstimateResult& r) {
  py::dict d;
  d["iterations"] = r.completion_iterations;
  d["converged"] = r.completion_converged;
  d["plane"] = r.completion_plane;
  return d;
}

py::dict other_objects_dict(const EstimateResult& r) {
  py::dict d;
  d["count"] = r.other_clusters;
  d["points"] = r.other_points;
  return d;
}

/// `estimate --json`'s keys, in its order, with plain Python values (lists for vectors).
py::dict estimate_dict(const Estimate& e) {
  const EstimateResult& r = e.result;
  py::dict d;
  d["volume_cm3"] = r.features.volume_cm3;
  d["weight_g"] = e.weight_g;
  d["depth_m"] = r.features.depth_m;
  d["support"] = support_name(r);
  d["z_plane_m"] = z_plane(r);
  py::dict aabb;
  aabb["min"] = vec3_list(r.aabb_min);
  aabb["max"] = vec3_list(r.aabb_max);
  d["aabb_m"] = aabb;
  d["watertight"] = r.watertight;
  d["method"] = e.method;
  d["method_used"] = strategy_name(r.strategy);
  d["points"] = points_dict(r.points);
  d["model"] = e.model;
  d["completion"] = completion_dict(r);
  d["other_clusters"] = r.other_clusters;
  d["other_objects"] = other_objects_dict(r);
  d["centroid_m"] = vec3_list(r.centroid_camera);
  d["timings_ms"] = timings_dict(r.timings_ms, e.total_ms);
  return d;
}

Estimate py_estimate(const ArrayLike& points, const std::string& method, const std::string& support,
                     double sor_alpha, double veil_deg, std::size_t smoothing_k,
                     const std::optional<std::filesystem::path>& model) {
  const EstimateParams params =
      PipelineArgs{method, support, sor_alpha, veil_deg, smoothing_k}.params();
  const std::optional<WeightModel> weights =
      model ? std::optional<WeightModel>(read_weight_model(*model)) : std::nullopt;
  PointCloud cloud;
  cloud.points = points_from(points.object, "points");
  Estimate e;
  e.method = method;
  {
    py::gil_scoped_release release;
    const Stopwatch clock;
    e.result = estimate_fruit(cloud, params);
    if (weights) e.weight_g = predict_weight_g(*weights, e.result.features);
    e.total_ms = clock.elapsed_ms();
  }
  if (weights) e.model = weight_model_name(weights->kind);
  return e;
}

Reconstruction py_reconstruct(const ArrayLike& points, const std::string& method,
                              const std::optional<std::string>& complete,
                              const std::string& support) {
  const SurfaceMethod surface = surface_method_from_name(method);  // Error for any other name
  // As the command line: the heightfield is closed by the table, there is nothing to mirror.
  const bool heightfield = method == "heightfield";
  if (heightfield && complete == "mirror") {
    throw Error(
        "reconstruct: method heightfield closes the view down to the table and takes no mirror "
        "completion (leave out complete or give complete='none')");
  }
  Reconstruction out;
  out.method = method;
  out.complete = heightfield ? "none" : complete.value_or("mirror");
  if (out.complete != "mirror" && out.complete != "none") {
    throw Error("reconstruct: complete must be 'mirror' or 'none', got '" + out.complete + "'");
  }
  EstimateParams params;
  params.strategy = {surface, out.complete == "mirror" ? Completion::kMirror : Completion::kNone};
  params.segment.support = support_from_name(support);
  PointCloud cloud;
  cloud.points = points_from(points.object, "points");
  {
    py::gil_scoped_release release;
    const Stopwatch clock;
    out.result = estimate_fruit(cloud, params);
    out.total_ms = clock.elapsed_ms();
  }
  return out;
}

/// `reconstruct --json`'s keys but `out` (no file is written).
py::dict reconstruction_dict(const Reconstruction& r) {
  py::dict d;
  d["method"] = r.method;
  d["complete"] = r.complete;
  d["volume_cm3"] = r.result.features.volume_cm3;
  d["watertight"] = r.result.watertight;
  d["vertices"] = r.result.mesh_camera.num_vertices();
  d["faces"] = r.result.mesh_camera.num_faces();
  d["points"] = points_dict(r.result.points);
  d["completion_plane"] = r.result.completion_plane;
  d["support"] = support_name(r.result);
  d["timings_ms"] = timings_dict(r.result.timings_ms, r.total_ms);
  return d;
}

// ---- audit -----------------------------------------------------------------------------------

py::dict topology_dict(const MeshTopology& t) {
  py::dict d;
  d["vertices"] = t.vertices;
  d["faces"] = t.faces;
  d["closed"] = t.closed;
  d["manifold"] = t.manifold;
  d["oriented"] = t.oriented;
  d["components"] = t.components;
  d["genus"] = t.genus;
  d["boundary_edges"] = t.boundary_edges;
  d["non_manifold_edges"] = t.non_manifold_edges;
  d["non_manifold_vertices"] = t.non_manifold_vertices;
  d["misoriented_edges"] = t.misoriented_edges;
  d["degenerate_faces"] = t.degenerate_faces;
  d["unreferenced_vertices"] = t.unreferenced_vertices;
  return d;
}

py::object cm3(const VolumeFigure& f) {
  return f.volume_m3 ? py::object(py::float_(*f.volume_m3 * kCubicMetresToCm3)) : py::none();
}

py::dict py_audit(const ArrayLike& vertices, const ArrayLike& faces,
                  const std::string& tetgen_switches, double tetgen_time_limit_s,
                  int ray_resolution) {
  const Mesh mesh = mesh_from(vertices.object, faces.object, "mesh");
  if (!(tetgen_time_limit_s >= 1e-3 && tetgen_time_limit_s <= 1e6)) {
    throw Error("tetgen_time_limit_s must be in [0.001, 1e6] seconds");
  }
  if (ray_resolution < 1) throw Error("ray_resolution must be at least 1");
  AuditParams params;
  params.tetgen.quality_switches = tetgen_switches;
  params.tetgen.time_limit_s = tetgen_time_limit_s;
  params.rays.resolution = ray_resolution;
  AuditResult audit;
  WeldResult welded;
  MeshTopology welded_topology;
  double topology_ms = 0, audit_ms = 0;
  {
    py::gil_scoped_release release;
    const Stopwatch topology_clock;
    welded = weld_coincident_vertices(mesh);
    welded_topology = analyze_topology(welded.mesh);
    topology_ms = topology_clock.elapsed_ms();
    const Stopwatch audit_clock;
    audit = audit_mesh(mesh, params);
    audit_ms = audit_clock.elapsed_ms();
  }
  py::dict d = topology_dict(audit.topology);
  d["self_intersecting"] = audit.self_intersecting;
  py::dict volume, reasons;
  for (const auto& [name, figure] :
       {std::pair<const char*, const VolumeFigure*>{"exact", &audit.exact},
        {"tetgen", &audit.tetgen},
        {"rays", &audit.rays}}) {
    volume[name] = cm3(*figure);
    if (!figure->volume_m3) reasons[name] = figure->reason;
  }
  d["volume_cm3"] = volume;
  d["volume_unavailable"] = reasons;
  d["volume_max_rel_disagreement"] = audit.max_rel_disagreement;
  py::dict rays, tetgen, timings;
  rays["resolution"] = params.rays.resolution;
  rays["rays"] = audit.rays_result.rays;
  rays["rays_hit"] = audit.rays_result.rays_hit;
  rays["odd_rays"] = audit.rays_result.odd_rays;
  d["rays"] = rays;
  tetgen["switches"] = params.tetgen.quality_switches;
  tetgen["nodes"] = audit.tetgen_result.nodes;
  tetgen["tets"] = audit.tetgen_result.tets;
  tetgen["steiner_points"] = audit.tetgen_result.steiner_points;
  d["tetgen"] = tetgen;
  d["coincident_vertices"] = welded.merged_vertices;
  d["welded"] = topology_dict(welded_topology);
  timings["topology"] = topology_ms;
  timings["audit"] = audit_ms;
  timings["exact"] = audit.exact.ms;
  timings["tetgen"] = audit.tetgen.ms;
  timings["rays"] = audit.rays.ms;
  d["timings_ms"] = timings;
  return d;
}

// ---- bindings --------------------------------------------------------------------------------

const char* const kMeshDoc =
    "(vertices, faces): (V, 3) float64 metres and (F, 3) uint32, counter-clockwise seen from "
    "outside, camera frame. Both view this object's memory (no copy).";

void bind_estimate(py::module_& m) {
  py::class_<Estimate>(m, "Estimate",
                       "The result of estimate(): every key of `fruitmesh estimate --json` as "
                       "an attribute, the closed mesh, and the fruit's point indices.")
      .def_property_readonly(
          "volume_cm3", [](const Estimate& e) { return e.result.features.volume_cm3; },
          "Volume of the closed fruit surface, cm^3.")
      .def_property_readonly(
          "weight_g", [](const Estimate& e) { return e.weight_g; },
          "Predicted weight, g, with a weight model; None without.")
      .def_property_readonly(
          "depth_m", [](const Estimate& e) { return e.result.features.depth_m; },
          "Camera z of the fruit cloud's centroid, m (D of paper 000's eq. 12).")
      .def_property_readonly(
          "support", [](const Estimate& e) { return support_name(e.result); },
          "'table' or 'none': what the fruit rested on.")
      .def_property_readonly(
          "z_plane_m", [](const Estimate& e) { return z_plane(e.result); },
          "The table plane's z in the fruit frame, m; None without a table.")
      .def_property_readonly(
          "aabb_m",
          [](const Estimate& e) {
            py::dict d;
            d["min"] = vec3_array(e.result.aabb_min);
            d["max"] = vec3_array(e.result.aabb_max);
            return d;
          },
          "{'min': (3,), 'max': (3,)}: the observed fruit's box in the fruit frame, m.")
      .def_property_readonly(
          "watertight", [](const Estimate& e) { return e.result.watertight; },
          "The mesh is closed, manifold and oriented.")
      .def_property_readonly(
          "method", [](const Estimate& e) { return e.method; }, "The method asked for.")
      .def_property_readonly(
          "method_used", [](const Estimate& e) { return strategy_name(e.result.strategy); },
          "The method that ran (heightfield-scaled hands over to mirror-hull without a table "
          "or past 25 degrees of view).")
      .def_property_readonly(
          "points", [](const Estimate& e) { return points_dict(e.result.points); },
          "{'input', 'plane', 'fruit'}: point counts.")
      .def_property_readonly(
          "model", [](const Estimate& e) { return e.model; }, "The weight model's kind, or None.")
      .def_property_readonly(
          "completion", [](const Estimate& e) { return completion_dict(e.result); },
          "{'iterations', 'converged', 'plane'} of the completion.")
      .def_property_readonly(
          "other_clusters", [](const Estimate& e) { return e.result.other_clusters; },
          "Objects above the table besides the fruit.")
      .def_property_readonly(
          "other_objects", [](const Estimate& e) { return other_objects_dict(e.result); },
          "{'count', 'points'}: the other objects and their point counts, largest first.")
      .def_property_readonly(
          "centroid_m", [](const Estimate& e) { return vec3_array(e.result.centroid_camera); },
          "(3,) the fruit cloud's centroid, camera frame, m.")
      .def_property_readonly(
          "timings_ms",
          [](const Estimate& e) { return timings_dict(e.result.timings_ms, e.total_ms); },
          "{stage: ms} of the chain, and 'total' for the whole call (the command line's "
          "'load' has no counterpart: the points came in memory).")
      .def_property_readonly(
          "mesh",
          [](py::object self) {
            return mesh_view(self.cast<const Estimate&>().result.mesh_camera, self);
          },
          kMeshDoc)
      .def_property_readonly(
          "fruit_indices",
          [](py::object self) {
            const std::vector<std::size_t>& i = self.cast<const Estimate&>().result.fruit_indices;
            return view(i.data(), {ssize(i.size())}, self);
          },
          "(n,) uint64: the fruit's points' indices in the input array, increasing (a view, no "
          "copy).")
      .def("to_dict", &estimate_dict,
           "The `fruitmesh estimate --json` object as a dict of plain Python values.")
      .def("__repr__", [](const Estimate& e) {
        return "<fruitmesh.Estimate " + std::string(strategy_name(e.result.strategy)) + " " +
               std::to_string(e.result.features.volume_cm3) + " cm^3>";
      });

  m.def("estimate", &py_estimate, py::arg("points"), FRUITMESH_PIPELINE_ARGS,
        py::arg("model") = py::none(),
        R"(One view of one fruit on a table to its volume, weight and closed mesh.

The chain of `fruitmesh estimate` (fruitmesh::estimate_fruit) with the command line's
defaults: the table plane, outliers, flying pixels, the fruit's cluster, its frame, the
completion and the closed surface.

points: (N, 3) array, camera frame (x right, y down, z forward), metres.
method: 'heightfield-scaled' (default), 'mirror-hull' (paper 000), 'revolution', 'hull',
  'alpha', 'mirror-alpha', 'wrap', 'mirror-wrap', 'poisson', 'mirror-poisson', 'afront',
  'mirror-afront' or 'heightfield'.
support: 'auto', 'table' or 'none' (what the fruit rests on).
sor_alpha, veil_deg, smoothing_k: the statistical outlier band (sigmas), the flying-pixel
  angle (degrees, 90 turns it off) and the smoothing neighbours (0 turns it off).
model: a weight model JSON from `fruitmesh calibrate` (str or path): sets weight_g.
Returns an Estimate. Raises fruitmesh.Error for bad input (no plane, no fruit, an unknown
method, an array that is not (N, 3) or holds NaN). Releases the GIL while it runs.)");

  py::class_<Reconstruction>(m, "Reconstruction",
                             "The result of reconstruct(): the closed mesh and the keys of "
                             "`fruitmesh reconstruct --json`.")
      .def_property_readonly(
          "mesh",
          [](py::object self) {
            return mesh_view(self.cast<const Reconstruction&>().result.mesh_camera, self);
          },
          kMeshDoc)
      .def_property_readonly(
          "vertices",
          [](py::object self) {
            return points_view(self.cast<const Reconstruction&>().result.mesh_camera.vertices,
                               self);
          },
          "(V, 3) float64, metres, camera frame (a view, no copy).")
      .def_property_readonly(
          "faces",
          [](py::object self) {
            return faces_view(self.cast<const Reconstruction&>().result.mesh_camera.faces, self);
          },
          "(F, 3) uint32, counter-clockwise seen from outside (a view, no copy).")
      .def_property_readonly(
          "volume_cm3", [](const Reconstruction& r) { return r.result.features.volume_cm3; },
          "Volume of the closed surface, cm^3.")
      .def_property_readonly(
          "watertight", [](const Reconstruction& r) { return r.result.watertight; },
          "The mesh is closed, manifold and oriented.")
      .def_readonly("method", &Reconstruction::method, "The strategy.")
      .def_readonly("complete", &Reconstruction::complete, "'mirror' or 'none'.")
      .def_property_readonly(
          "points", [](const Reconstruction& r) { return points_dict(r.result.points); },
          "{'input', 'plane', 'fruit'}: point counts.")
      .def_property_readonly(
          "completion_plane", [](const Reconstruction& r) { return r.result.completion_plane; },
          "The mirror plane: 'paper', 'rim', 'silhouette', or 'none'.")
      .def_property_readonly(
          "support", [](const Reconstruction& r) { return support_name(r.result); },
          "'table' or 'none'.")
      .def_property_readonly(
          "timings_ms",
          [](const Reconstruction& r) { return timings_dict(r.result.timings_ms, r.total_ms); },
          "{stage: ms}, and 'total'.")
      .def("to_dict", &reconstruction_dict,
           "The `fruitmesh reconstruct --json` object (without 'out') as a dict.")
      .def("__repr__", [](const Reconstruction& r) {
        return "<fruitmesh.Reconstruction " + r.method + " complete=" + r.complete + " " +
               std::to_string(r.result.features.volume_cm3) + " cm^3>";
      });

  m.def("reconstruct", &py_reconstruct, py::arg("points"), py::arg("method") = "hull",
        py::arg("complete") = py::none(), py::arg("support") = "auto",
        R"(One view's fruit closed by one surface strategy, as `fruitmesh reconstruct` does.

points: (N, 3) array, camera frame, metres; segmented as estimate() does.
method: 'hull' (default), 'alpha', 'wrap', 'poisson', 'afront' or 'heightfield'.
complete: 'mirror' (paper 000's mirror completion first) or 'none'; None (default) means
  'mirror', except for 'heightfield', which takes no completion ('mirror' with it is an Error).
support: 'auto', 'table' or 'none'.
Returns a Reconstruction (mesh, watertight, volume_cm3, ...). A strategy that makes no closed
surface raises fruitmesh.Error with its reason, as the command line exits 2 with it. Releases
the GIL while it runs.)");
}

void bind_files_and_audit(py::module_& m) {
  m.def("read_cloud", &py_read_cloud, py::arg("path"),
        R"(A point cloud file (.ply .pcd .xyz .xyzn .txt .pts) as an (N, 3) float64 array, metres.

Points with a NaN or infinite coordinate are dropped, as every fruitmesh reader does; normals
and colours are not returned. The array owns the reader's buffer (no copy). Raises
fruitmesh.Error for a missing or malformed file.)");
  m.def("read_mesh", &py_read_mesh, py::arg("path"),
        R"(A mesh file (.ply .obj .off .stl) as (vertices (V, 3) float64, faces (F, 3) uint32).

Polygons are fan-triangulated. Both arrays share one buffer of the reader (no copy). Raises
fruitmesh.Error for a missing or malformed file.)");
  m.def("read_image", &py_read_image, py::arg("path"),
        "A PNG of any colour type as an (H, W, 3) uint8 RGB array (no copy). Raises "
        "fruitmesh.Error for a missing or malformed file.");
  m.def("read_labels", &py_read_labels, py::arg("path"),
        "An 8- or 16-bit instance label PNG as an (H, W) uint16 array (no copy).");
  m.def("read_depth", &py_read_depth, py::arg("path"), py::arg("intrinsics"),
        R"(A 16-bit depth PNG as an (H, W) uint16 array in the intrinsics' depth unit (no copy).

intrinsics: a file (fruitmesh, Open3D, RealSense or ROS; JSON or YAML) or a dict in one of
those formats; Error when it states another image size.)");
  m.def("depth_to_points", &py_depth_to_points, py::arg("depth"), py::arg("intrinsics"),
        R"(A depth image's points, (N, 3) float64, camera frame, metres, in pixel order.

depth: (H, W) uint16 in the intrinsics' depth unit (0: no depth). intrinsics: a file or a
dict, as read_depth takes. A distorted lens's pixels are undistorted first.)");

  m.def("audit", &py_audit, py::arg("vertices"), py::arg("faces"),
        py::arg("tetgen_switches") = TetgenParams{}.quality_switches,
        py::arg("tetgen_time_limit_s") = TetgenParams{}.time_limit_s,
        py::arg("ray_resolution") = RayVolumeParams{}.resolution,
        R"(What a mesh is and its volume three ways, as `fruitmesh audit --json` reports it.

vertices: (V, 3) metres; faces: (F, 3) integer vertex indices.
Returns a dict: vertices, faces, closed, manifold, oriented, components, genus, the counts
behind them, self_intersecting, volume_cm3 {exact, tetgen, rays} (None where a method cannot
apply, with its reason in volume_unavailable), volume_max_rel_disagreement, rays, tetgen,
coincident_vertices, welded (the topology after merging them) and timings_ms. Raises
fruitmesh.Error for a mesh with no faces or a face index out of range. Releases the GIL.)");
}

}  // namespace

void bind_module(py::module_& m) {
  m.doc() =
      "fruitmesh: depth-camera point clouds of fruit to closed meshes, volumes and weights; "
      "mesh audits; pile registration; the virtual rig; paper 001's grading. Arrays are numpy, "
      "float64 metres. docs/python.md has an example of every function.";
  m.attr("__version__") = FRUITMESH_VERSION;
  py::register_exception<Error>(m, "Error", PyExc_ValueError).attr("__doc__") =
      "Bad input: a file that cannot be read, a malformed header, an array of the wrong shape, "
      "degenerate geometry (fruitmesh::Error; the command line's exit code 2). A ValueError.";
  bind_files_and_audit(m);
  bind_estimate(m);
  bind_scenes(m);
}

}  // namespace fruitmesh::python

PYBIND11_MODULE(fruitmesh, m) { fruitmesh::python::bind_module(m); }
