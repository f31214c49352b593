// fruitmesh batch MANIFEST.csv --method NAME --out RESULTS.csv [--jobs N]: every sample of a
// manifest estimated in parallel; a failed sample is a row with its error, never a crash.

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <optional>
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
  std::string shard;
  bool all = false;
  bool json = false;
};

double median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

/// Progress on stderr: a bar redrawn in place on a terminal (at most ten times a second), and
/// a line about every 5% otherwise, so that a log file shows life without flooding.
class Progress {
 public:
  explicit Progress(std::size_t total)
      : total_(total),
        terminal_(isatty(STDERR_FILENO) != 0),
        step_(std::max<std::size_t>(1, total / 20)) {}
  void operator()(std::size_t done) {
    if (!terminal_) {
      if (done % step_ == 0 || done == total_)
        std::cerr << "batch: " << done << "/" << total_ << "\n";
      return;
    }
    const double now = clock_.elapsed_ms();
    if (done != total_ && now - last_ms_ < kRedrawMs) return;
    last_ms_ = now;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(kWidth * done / std::max<std::size_t>(1, total_));
    std::cerr << "\rbatch [" << std::string(static_cast<std::size_t>(filled), '#')
              << std::string(static_cast<std::size_t>(kWidth - filled), '.') << "] " << done << "/"
              << total_ << ", " << static_cast<int>(now / 1e3) << " s"
              << (done == total_ ? "\n" : "") << std::flush;
  }

 private:
  static constexpr double kRedrawMs = 100.0;
  std::size_t total_;
  bool terminal_;
  std::size_t step_;
  Stopwatch clock_;
  double last_ms_ = -kRedrawMs;
};

void run_batch_command(const BatchOptions& o) {
  BatchParams params;
  params.estimate = estimate_params(o.pipeline);
  params.jobs = o.jobs;
  params.all_objects = o.all;
  const std::optional<Shard> shard =
      o.shard.empty() ? std::nullopt : std::optional<Shard>(parse_shard(o.shard));
  const Manifest manifest = read_manifest(o.manifest);
  // A shard runs its rows of the manifest as a manifest of their own.
  Manifest selected = manifest;
  std::vector<std::size_t> rows;
  if (shard) {
    rows = shard_rows(manifest.rows.size(), *shard);
    selected.rows.clear();
    for (std::size_t i : rows) selected.rows.push_back(manifest.rows[i]);
  }
  std::vector<std::filesystem::path> files;
  for (const ManifestRow& row : selected.rows) files.push_back(row.file);

  Stopwatch clock;
  Progress progress(files.size());
  const auto outcomes =
      run_batch(files, params, [&](std::size_t done, std::size_t) { progress(done); });
  std::vector<std::size_t> row_samples;
  CsvTable table = batch_results_table(selected, outcomes, o.all, &row_samples);
  if (shard) {
    for (std::size_t& sample : row_samples) sample = rows[sample];
    add_shard_columns(table, *shard, row_samples, manifest.rows.size());
  }
  write_csv(o.out, table);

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
  const auto [cmd, o] =
      add_command(root, "batch", "Estimate every sample of a manifest", run_batch_command);
  cmd->add_option("MANIFEST", o->manifest, "Manifest CSV (file,mass_g,...)")->required();
  add_pipeline_options(*cmd, o->pipeline);
  cmd->add_option("--out", o->out, "Results CSV to write")->required();
  cmd->add_option("--jobs", o->jobs, "Worker threads (default 1)")->check(CLI::Range(1, 256));
  cmd->add_option("--shard", o->shard,
                  "I/N: only the manifest's rows I, I+N, I+2N, ... (one job of an array; join "
                  "the shards with 'fruitmesh merge')");
  cmd->add_flag("--all", o->all,
                "Every object of each view, one row each (column object_id, 0 the largest)");
  cmd->add_flag("--json", o->json, "Print the summary as one JSON object");
}

}  // namespace fruitmesh::cli

namespace fruitmesh::cli {
namespace {

struct MergeOptions {
  std::vector<std::string> shards;
  std::string out;
  bool json = false;
};

void run_merge(const MergeOptions& o) {
  std::vector<CsvTable> tables;
  for (const std::string& file : o.shards) tables.push_back(read_csv(file));
  const CsvTable merged = merge_shards(tables, o.shards);
  write_csv(o.out, merged);
  if (o.json) {
    print_json({{"shards", o.shards.size()}, {"rows", merged.rows.size()}, {"out", o.out}});
  } else {
    std::printf("%zu shards, %zu rows -> %s\n", o.shards.size(), merged.rows.size(), o.out.c_str());
  }
}

}  // namespace

void register_merge(CLI::App& root) {
  const auto [cmd, o] = add_command(
      root, "merge", "Join the results of batch --shard I/N into the table one batch would write",
      run_merge);
  cmd->add_option("SHARDS", o->shards, "Results CSVs of batch --shard, one per shard")->required();
  cmd->add_option("--out", o->out, "Joined results CSV to write")->required();
  add_json_flag(*cmd, o->json);
}

}  // namespace fruitmesh::cli
