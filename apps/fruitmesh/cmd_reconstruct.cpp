// fruitmesh reconstruct INPUT --method NAME [--complete mirror|none] --out MESH: one view's
// fruit segmented as estimate does, closed by one strategy, written in the camera frame.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/pipeline/batch.hpp"
#include "fruitmesh/pipeline/estimate.hpp"

namespace fruitmesh::cli {
namespace {

struct ReconstructOptions {
  std::string input;
  std::string method = "hull";
  std::string complete = "mirror";
  bool complete_given = false;
  std::string support = "auto";
  std::string out;
  bool json = false;
};

void run_reconstruct(const ReconstructOptions& o) {
  // The heightfield is closed by the table itself: there is no hidden side to mirror.
  const bool heightfield = o.method == "heightfield";
  if (heightfield && o.complete_given && o.complete == "mirror") {
    throw Error(
        "reconstruct: --method heightfield closes the view down to the table and takes "
        "no mirror completion (leave out --complete or give --complete none)");
  }
  const std::string complete = heightfield ? "none" : o.complete;
  EstimateParams params;
  params.strategy = {surface_method_from_name(o.method),
                     complete == "mirror" ? Completion::kMirror : Completion::kNone};
  const std::string name = strategy_name(params.strategy);
  params.segment.support = support_from_name(o.support);
  mesh_format_from_path(o.out);  // refuse a bad extension before the work

  Stopwatch total;
  const PointCloud cloud = load_view(o.input);
  EstimateResult result;
  try {
    result = estimate_fruit(cloud, params);
  } catch (const Error& e) {
    throw Error(o.input + ": " + e.what());
  }
  write_mesh(o.out, result.mesh_camera);
  const double ms = total.elapsed_ms();
  if (!o.json) {
    std::printf("%s: %s, volume %.3f cm^3, watertight %s, %zu vertices, %zu faces, %.1f ms\n",
                o.input.c_str(), name.c_str(), result.features.volume_cm3,
                yes_no(result.watertight), result.mesh_camera.num_vertices(),
                result.mesh_camera.num_faces(), ms);
    std::printf("  mesh: %s\n", o.out.c_str());
    return;
  }
  Json j;
  j["method"] = o.method;
  j["complete"] = complete;
  j["volume_cm3"] = result.features.volume_cm3;
  j["watertight"] = result.watertight;
  j["vertices"] = result.mesh_camera.num_vertices();
  j["faces"] = result.mesh_camera.num_faces();
  j["points"] = {{"input", result.points.input},
                 {"plane", result.points.plane},
                 {"fruit", result.points.fruit}};
  j["completion_plane"] = result.completion_plane;
  j["support"] = result.on_table ? "table" : "none";
  j["out"] = o.out;
  j["timings_ms"] = timings_json({}, result.timings_ms, {{"total", ms}});
  print_json(j);
}

}  // namespace

void register_reconstruct(CLI::App& root) {
  const auto [cmd, o] = add_command(
      root, "reconstruct", "Closed fruit mesh from one view by one strategy (docs/strategies.md)",
      run_reconstruct);
  cmd->add_option("INPUT", o->input,
                  "Cloud (.ply .pcd .xyz) in the camera frame, or a 16-bit depth .png with its "
                  "intrinsics .json beside it")
      ->required();
  cmd->add_option("--method", o->method,
                  "hull (default), alpha, wrap, poisson, afront or heightfield")
      ->check(CLI::IsMember({"hull", "alpha", "wrap", "poisson", "afront", "heightfield"}));
  cmd->add_option("--complete", o->complete,
                  "mirror: paper 000's mirror completion first (default, except for "
                  "heightfield); none: observed points")
      ->check(CLI::IsMember({"mirror", "none"}))
      ->each(mark_given(o->complete_given));
  cmd->add_option("--out", o->out, "Mesh to write (.ply .obj .off .stl; camera frame, metres)")
      ->required();
  add_support_option(*cmd, o->support);
  add_json_flag(*cmd, o->json);
}

}  // namespace fruitmesh::cli
