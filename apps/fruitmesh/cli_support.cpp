#include "cli_support.hpp"

#include <CLI/CLI.hpp>
#include <iostream>

namespace fruitmesh::cli {

void print_json(const Json& json) {
  // Non-finite doubles dump as null, which scripts read as "not available".
  std::cout << json.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << '\n';
}

void add_pipeline_options(CLI::App& command, PipelineOptions& o) {
  command.add_option("--method", o.method,
                     "heightfield-scaled (default: the height field and the fruit shape factor, "
                     "mirror-hull without a table or past 25 degrees of view), mirror-hull "
                     "(paper 000), revolution, hull, alpha, mirror-alpha, wrap, mirror-wrap, "
                     "poisson, mirror-poisson, afront, mirror-afront or heightfield "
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
  command
      .add_option("--support", o.support,
                  "What the fruit rests on: auto (a table when a plane is found, default), "
                  "table, or none (hanging fruit, segmented crops)")
      ->check(CLI::IsMember({"auto", "table", "none"}));
}

EstimateParams estimate_params(const PipelineOptions& o) {
  EstimateParams params;
  params.method = volume_method_from_name(o.method);
  params.segment.outliers.alpha = o.sor_alpha;
  params.segment.veil.max_incidence_deg = o.veil_deg;
  params.smoothing_k = o.smoothing_k;
  params.segment.support = support_from_name(o.support);
  return params;
}

}  // namespace fruitmesh::cli
