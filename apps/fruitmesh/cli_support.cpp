#include "cli_support.hpp"

#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <sstream>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_io.hpp"

namespace fruitmesh::cli {
namespace {

// A base-camera transform whose rotation is off orthonormal by more than this is not rigid:
// a 4x4 written with 6-7 significant digits is orthonormal to about 1e-6.
constexpr double kRigidTolerance = 1e-5;

}  // namespace

Mat4 read_transform(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw_file_error(file, "cannot open");
  std::stringstream text;
  text << in.rdbuf();
  const Json j = Json::parse(text.str(), nullptr, false);
  if (j.is_discarded()) throw_file_error(file, "not valid JSON");
  const Json& m = j.is_object() && j.contains("T_base_camera") ? j["T_base_camera"] : j;
  if (!m.is_array() || m.size() != 4) throw_file_error(file, "expected a 4x4 array of numbers");
  Mat4 T;
  for (int r = 0; r < 4; ++r) {
    const Json& row = m[static_cast<std::size_t>(r)];
    if (!row.is_array() || row.size() != 4) {
      throw_file_error(file, "expected a 4x4 array of numbers");
    }
    for (int c = 0; c < 4; ++c) {
      const Json& v = row[static_cast<std::size_t>(c)];
      if (!v.is_number()) throw_file_error(file, "expected a 4x4 array of numbers");
      T(r, c) = v.get<double>();
    }
  }
  const Mat3 R = T.topLeftCorner<3, 3>();
  if (!T.allFinite() ||
      (R * R.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff() > kRigidTolerance ||
      R.determinant() < 0.0 || T.row(3).cwiseAbs().maxCoeff() != T(3, 3) || T(3, 3) != 1.0) {
    throw_file_error(file, "not a rigid transform (rotation, translation, last row 0 0 0 1)");
  }
  return T;
}

void print_json(const Json& json) {
  // Non-finite doubles dump as null, which scripts read as "not available".
  std::cout << json.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << '\n';
}

Json timings_json(const Timings& before, const Timings& stages, const Timings& after) {
  Json timings = Json::object();
  const auto add = [&](const Timings& part) {
    for (const auto& [stage, ms] : part) timings[stage] = ms;
  };
  add(before);
  add(stages);
  add(after);
  return timings;
}

void add_json_flag(CLI::App& command, bool& json) {
  command.add_flag("--json", json, "Print one JSON object instead of text");
}

void add_pipeline_options(CLI::App& command, PipelineOptions& o) {
  command.add_option("--method", o.method,
                     "One of " + offered_strategy_names() + "; default " + o.method +
                         " (the height field and the fruit shape factor, mirror-hull without "
                         "a table or past " +
                         std::to_string(static_cast<int>(kHeightfieldMaxTiltDeg)) +
                         " degrees of view); mirror-hull is paper 000's "
                         "(docs/pipeline.md, docs/strategies.md)");
  command
      .add_option("--sor-alpha", o.sor_alpha,
                  "Statistical outlier band, sigmas (eqs. 1-3; default 3)")
      ->check(CLI::PositiveNumber);
  command
      .add_option("--veil-deg", o.veil_deg,
                  "Drop flying pixels whose normal is further than this from the ray "
                  "(default 80; 90 turns it off)")
      ->check(CLI::Range(1.0, 90.0));
  command.add_option("--smoothing-k", o.smoothing_k,
                     "Smooth fruit points onto the plane of k neighbours (default 20; 0 off)");
  add_support_option(command, o.support);
}

void add_support_option(CLI::App& command, std::string& support) {
  command
      .add_option("--support", support,
                  "What the fruit rests on: auto (a table when a plane is found, default), "
                  "table, or none (hanging fruit, segmented crops)")
      ->check(CLI::IsMember({"auto", "table", "none"}));
}

EstimateParams estimate_params(const PipelineOptions& o) {
  EstimateParams params;
  params.strategy = strategy_from_name(o.method);
  params.segment.outliers.alpha = o.sor_alpha;
  params.segment.veil.max_incidence_deg = o.veil_deg;
  params.smoothing_k = o.smoothing_k;
  params.segment.support = support_from_name(o.support);
  return params;
}

void add_template_cache_option(CLI::App& command, std::vector<std::string>& caches) {
  command.add_option("--template-cache", caches,
                     "Prepared template file, once per --template in the same order: read when "
                     "it exists (refused when stale: another mesh, settings or version), else "
                     "prepared and written (docs/registration.md, \"Speed\")");
}

std::vector<std::unique_ptr<PoseTemplate>> prepare_templates(const std::vector<std::string>& meshes,
                                                             const std::vector<std::string>& caches,
                                                             const TemplateParams& params) {
  if (!caches.empty() && caches.size() != meshes.size()) {
    throw Error("--template-cache given " + std::to_string(caches.size()) + " times for " +
                std::to_string(meshes.size()) + " templates (once per --template, in order)");
  }
  std::vector<std::unique_ptr<PoseTemplate>> models;
  for (std::size_t k = 0; k < meshes.size(); ++k) {
    try {
      models.push_back(std::make_unique<PoseTemplate>(
          caches.empty() ? PoseTemplate(read_mesh(meshes[k]).mesh, params)
                         : cached_template(meshes[k], caches[k], params)));
    } catch (const Error& e) {
      const std::string what = e.what();
      // Errors of the cache name its file already; the mesh's name the mesh.
      throw Error(what.rfind(meshes[k], 0) == 0 ||
                          (!caches.empty() && what.rfind(caches[k], 0) == 0)
                      ? what
                      : meshes[k] + ": " + what);
    }
  }
  return models;
}

}  // namespace fruitmesh::cli
