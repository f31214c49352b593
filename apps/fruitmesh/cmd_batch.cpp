// fruitmesh batch MANIFEST.csv --method NAME --out RESULTS.csv [--jobs N]: every sample of a
// manifest estimated in parallel; a failed sample is a row with its error, never a crash.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "fruitmesh/pipeline/batch.hpp"

namespace fruitmesh::cli {
namespace {

struct BatchOptions {
  std::string manifest;
  PipelineOptions pipeline;
  std::string out;
  int jobs = 1;
  bool all = false;
  bool json = false;
};

double median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

void run_batch_command(const BatchOptions& o) {
  BatchParams params;
  params.estimate = estimate_params(o.pipeline);
  params.jobs = o.jobs;
  params.all_objects = o.all;
  const Manifest manifest = read_manifest(o.manifest);
  std::vector<std::filesystem::path> files;
  for (const ManifestRow& row : manifest.rows) files.push_back(row.file);

  Stopwatch clock;
  // Progress on stderr about every 5%, so a long run shows life without flooding the log.
  const std::size_t step = std::max<std::size_t>(1, files.size() / 20);
  const auto outcomes = run_batch(files, params, [&](std::size_t done, std::size_t total) {
    if (done % step == 0 || done == total) std::cerr << "batch: " << done << "/" << total << "\n";
  });
  write_csv(o.out, batch_results_table(manifest, outcomes, o.all));

  std::size_t errors = 0;
  std::vector<double> ms;
  for (const SampleOutcome& outcome : outcomes) {
    errors += !outcome.ok;
    if (outcome.ok) ms.push_back(outcome.ms);
  }
  if (o.json) {
    print_json({{"samples", outcomes.size()},
                {"ok", outcomes.size() - errors},
                {"errors", errors},
                {"median_ms", median(ms)},
                {"wall_ms", clock.elapsed_ms()},
                {"out", o.out}});
  } else {
    std::printf("%zu samples, %zu ok, %zu errors; median %.2f ms per sample; %.1f s wall -> %s\n",
                outcomes.size(), outcomes.size() - errors, errors, median(ms),
                clock.elapsed_ms() / 1e3, o.out.c_str());
  }
}

}  // namespace

void register_batch(CLI::App& root) {
  auto o = std::make_shared<BatchOptions>();
  CLI::App* cmd = root.add_subcommand("batch", "Estimate every sample of a manifest");
  cmd->add_option("MANIFEST", o->manifest, "Manifest CSV (file,mass_g,...)")->required();
  add_pipeline_options(*cmd, o->pipeline);
  cmd->add_option("--out", o->out, "Results CSV to write")->required();
  cmd->add_option("--jobs", o->jobs, "Worker threads (default 1)")->check(CLI::Range(1, 256));
  cmd->add_flag("--all", o->all,
                "Every object of each view, one row each (column object_id, 0 the largest)");
  cmd->add_flag("--json", o->json, "Print the summary as one JSON object");
  cmd->callback([o] { run_batch_command(*o); });
}

}  // namespace fruitmesh::cli
