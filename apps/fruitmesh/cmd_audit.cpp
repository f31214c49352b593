// fruitmesh audit MESH [--repair OUT] [--tets-out FILE] [--json]: what a mesh is (counts,
// closed, manifold, oriented, self-intersecting, components, genus), its volume three ways
// (exact, TetGen, rays) with their largest disagreement, what welding coincident vertices would
// change, and on request the repaired mesh and the tetrahedra.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/core/mesh_topology.hpp"
#include "fruitmesh/volume/audit.hpp"
#include "fruitmesh/volume/mesh_repair.hpp"

namespace fruitmesh::cli {
namespace {

constexpr double kCubicMetresToCm3 = 1e6;

struct AuditOptions {
  std::string mesh;
  std::string repair_out;
  std::string tets_out;
  std::string tetgen_switches = TetgenParams{}.quality_switches;
  double tetgen_time_limit_s = TetgenParams{}.time_limit_s;
  int ray_resolution = RayVolumeParams{}.resolution;
  std::size_t max_hole_edges = RepairParams{}.max_hole_edges;
  bool json = false;
};

Json topology_json(const MeshTopology& t) {
  Json j;
  j["vertices"] = t.vertices;
  j["faces"] = t.faces;
  j["closed"] = t.closed;
  j["manifold"] = t.manifold;
  j["oriented"] = t.oriented;
  j["components"] = t.components;
  j["genus"] = t.genus ? Json(*t.genus) : Json(nullptr);
  j["boundary_edges"] = t.boundary_edges;
  j["non_manifold_edges"] = t.non_manifold_edges;
  j["non_manifold_vertices"] = t.non_manifold_vertices;
  j["misoriented_edges"] = t.misoriented_edges;
  j["degenerate_faces"] = t.degenerate_faces;
  j["unreferenced_vertices"] = t.unreferenced_vertices;
  return j;
}

Json cm3(const VolumeFigure& f) {
  return f.volume_m3 ? Json(*f.volume_m3 * kCubicMetresToCm3) : Json(nullptr);
}

std::string figure_text(const VolumeFigure& f) {
  return f.volume_m3 ? std::to_string(*f.volume_m3 * kCubicMetresToCm3) + " cm^3"
                     : "n/a (" + f.reason + ")";
}

std::string scientific(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1e", value);
  return text;
}

void print_text(const std::string& file, const AuditResult& a, const WeldResult& welded,
                const MeshTopology& wt, const RepairResult* repair) {
  const MeshTopology& t = a.topology;
  std::cout << file << ": " << t.vertices << " vertices, " << t.faces << " faces\n"
            << "  closed " << yes_no(t.closed) << ", manifold " << yes_no(t.manifold)
            << ", oriented " << yes_no(t.oriented) << ", self-intersecting "
            << yes_no(a.self_intersecting) << ", components " << t.components << ", genus "
            << (t.genus ? std::to_string(*t.genus) : std::string("n/a")) << "\n"
            << "  boundary edges " << t.boundary_edges << ", non-manifold edges "
            << t.non_manifold_edges << ", non-manifold vertices " << t.non_manifold_vertices
            << ", degenerate faces " << t.degenerate_faces << "\n"
            << "  volume, exact signed tetrahedra: " << figure_text(a.exact) << "\n"
            << "  volume, TetGen tetrahedra:       " << figure_text(a.tetgen) << "\n"
            << "  volume, ray integral:            " << figure_text(a.rays) << " ("
            << a.rays_result.rays << " rays, " << a.rays_result.odd_rays << " odd)\n"
            << "  largest disagreement: "
            << (a.max_rel_disagreement ? scientific(*a.max_rel_disagreement) : "n/a") << "\n";
  std::cout << "  coincident vertices " << welded.merged_vertices;
  if (welded.merged_vertices > 0) {
    std::cout << " (welded by position: " << wt.degenerate_faces << " degenerate faces, "
              << wt.non_manifold_edges << " non-manifold edges, " << wt.non_manifold_vertices
              << " non-manifold vertices)";
  }
  std::cout << "\n";
  if (repair != nullptr) {
    std::cout << "  repair: " << repair->changes.size() << " kinds of change";
    if (repair->holes_left > 0) std::cout << ", " << repair->holes_left << " holes left open";
    if (repair->self_intersections_left) std::cout << ", faces still cross";
    std::cout << "\n";
    for (const RepairChange& c : repair->changes) std::cout << "    " << c.description << "\n";
  }
}

void run_audit(const AuditOptions& options) {
  // Refuse bad output names before the work, so that nothing is written on failure.
  if (!options.repair_out.empty()) mesh_format_from_path(options.repair_out);
  if (!options.tets_out.empty()) {
    const std::string ext = lowercase_extension(options.tets_out);
    if (ext != "mesh" && ext != "vtk") {
      throw_file_error(options.tets_out, "tetrahedra are written as .mesh (MEDIT) or .vtk");
    }
  }

  Stopwatch total;
  const LoadedMesh loaded = read_mesh(options.mesh);
  const double read_ms = total.elapsed_ms();

  Stopwatch topology_clock;
  const WeldResult welded = weld_coincident_vertices(loaded.mesh);
  const MeshTopology welded_topology = analyze_topology(welded.mesh);
  const double topology_ms = topology_clock.elapsed_ms();

  AuditParams params;
  params.tetgen.quality_switches = options.tetgen_switches;
  params.tetgen.time_limit_s = options.tetgen_time_limit_s;
  params.tetgen.keep_tets = !options.tets_out.empty();
  params.rays.resolution = options.ray_resolution;
  Stopwatch audit_clock;
  const AuditResult audit = audit_mesh(loaded.mesh, params);
  const double audit_ms = audit_clock.elapsed_ms();
  if (!options.tets_out.empty() && !audit.tetgen.volume_m3) {
    throw_file_error(options.tets_out, "no tetrahedra to write: " + audit.tetgen.reason);
  }

  std::unique_ptr<RepairResult> repair;
  double repair_ms = 0;
  if (!options.repair_out.empty()) {
    Stopwatch repair_clock;
    RepairParams repair_params;
    repair_params.max_hole_edges = options.max_hole_edges;
    repair = std::make_unique<RepairResult>(repair_mesh(loaded.mesh, repair_params));
    repair_ms = repair_clock.elapsed_ms();
  }

  // Everything is computed: write, and take back the first file if the second cannot be.
  if (!options.tets_out.empty()) write_tets(options.tets_out, audit.tetgen_result.mesh);
  if (repair) {
    try {
      write_mesh(options.repair_out, repair->mesh);
    } catch (...) {
      if (!options.tets_out.empty()) std::filesystem::remove(options.tets_out);
      throw;
    }
  }

  if (!options.json) {
    print_text(options.mesh, audit, welded, welded_topology, repair.get());
    return;
  }
  Json j;
  j["file"] = options.mesh;
  j.update(topology_json(audit.topology));
  j["self_intersecting"] = audit.self_intersecting;
  j["volume_cm3"] = {
      {"exact", cm3(audit.exact)}, {"tetgen", cm3(audit.tetgen)}, {"rays", cm3(audit.rays)}};
  Json reasons = Json::object();
  for (const auto& [name, figure] :
       {std::pair<const char*, const VolumeFigure*>{"exact", &audit.exact},
        {"tetgen", &audit.tetgen},
        {"rays", &audit.rays}}) {
    if (!figure->volume_m3) reasons[name] = figure->reason;
  }
  j["volume_unavailable"] = reasons;
  j["volume_max_rel_disagreement"] =
      audit.max_rel_disagreement ? Json(*audit.max_rel_disagreement) : Json(nullptr);
  j["rays"] = {{"resolution", params.rays.resolution},
               {"rays", audit.rays_result.rays},
               {"rays_hit", audit.rays_result.rays_hit},
               {"odd_rays", audit.rays_result.odd_rays}};
  j["tetgen"] = {{"switches", params.tetgen.quality_switches},
                 {"nodes", audit.tetgen_result.nodes},
                 {"tets", audit.tetgen_result.tets},
                 {"steiner_points", audit.tetgen_result.steiner_points}};
  j["coincident_vertices"] = welded.merged_vertices;
  j["welded"] = topology_json(welded_topology);
  j["dropped_nonfinite"] = loaded.dropped_nonfinite;
  j["polygons_triangulated"] = loaded.polygons_triangulated;
  if (repair) {
    Json changes = Json::array();
    for (const RepairChange& c : repair->changes) {
      changes.push_back({{"kind", c.kind}, {"count", c.count}, {"description", c.description}});
    }
    j["repair"] = {{"out", options.repair_out},
                   {"changes", changes},
                   {"holes_left", repair->holes_left},
                   {"self_intersections_left", repair->self_intersections_left},
                   {"result", topology_json(analyze_topology(repair->mesh))}};
  }
  if (!options.tets_out.empty()) j["tets_out"] = options.tets_out;
  j["timings_ms"] = {{"read", read_ms},           {"topology", topology_ms},
                     {"audit", audit_ms},         {"exact", audit.exact.ms},
                     {"tetgen", audit.tetgen.ms}, {"rays", audit.rays.ms},
                     {"repair", repair_ms}};
  print_json(j);
}

}  // namespace

void register_audit(CLI::App& root) {
  const auto [cmd, options] = add_command(
      root, "audit",
      "Report a mesh's topology (closed, manifold, oriented, self-intersecting, components, "
      "genus), its volume three ways (exact, TetGen, rays), and what welding coincident "
      "vertices changes; optionally write the repaired mesh and the tetrahedra",
      run_audit);
  cmd->add_option("MESH", options->mesh, "Mesh file (.ply .obj .off .stl)")->required();
  cmd->add_option("--repair", options->repair_out,
                  "Write the repaired mesh here (weld, drop degenerate faces, orient, fill "
                  "small holes) and report each change");
  cmd->add_option("--tets-out", options->tets_out,
                  "Write TetGen's tetrahedra here (.mesh MEDIT or .vtk legacy VTK)");
  cmd->add_option("--tetgen-switches", options->tetgen_switches,
                  "TetGen quality switches, e.g. q1.414a1e-8 (default: none)");
  cmd->add_option("--tetgen-time-limit", options->tetgen_time_limit_s,
                  "Seconds TetGen may run before it is stopped and its figure is null")
      ->capture_default_str()
      ->check(CLI::Range(1e-3, 1e6));
  cmd->add_option("--ray-resolution", options->ray_resolution,
                  "Rays across the longer side of the mesh's xy extent")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-hole-edges", options->max_hole_edges,
                  "Repair fills holes with at most this many boundary edges")
      ->capture_default_str();
  add_json_flag(*cmd, options->json);
}

}  // namespace fruitmesh::cli
