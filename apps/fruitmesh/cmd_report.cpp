// fruitmesh report RESULTS.csv|compare.json|register.json --out report.html: one
// self-contained HTML page of a run, with its plots and sortable tables.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "fruitmesh/core/dataset.hpp"
#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"
#include "fruitmesh/report/report.hpp"

namespace fruitmesh::cli {
namespace {

struct ReportOptions {
  std::string input;
  std::string out;
};

void run_report(const ReportOptions& o) {
  const std::string name = std::filesystem::path(o.input).filename().string();
  std::string html;
  if (lowercase_extension(o.input) == "csv") {
    html = report::results_page(read_csv(o.input), name);
  } else {
    const MappedFile file(o.input);
    const nlohmann::json j = nlohmann::json::parse(file.bytes(), nullptr, false);
    if (j.is_discarded()) throw_file_error(o.input, "not valid JSON");
    try {
      if (j.is_object() && j.contains("objects")) {
        html = report::register_page(j, name);
      } else if (j.is_object() && j.contains("strategies")) {
        html = report::compare_page(j, name, std::filesystem::path(o.input).parent_path());
      } else {
        throw_file_error(o.input, "neither register's JSON (objects) nor compare's (strategies)");
      }
    } catch (const nlohmann::json::exception& e) {
      throw_file_error(o.input, std::string("a field of the wrong type (") + e.what() + ")");
    }
  }
  write_file_atomically(o.out, html);
  std::printf("%s -> %s (%zu bytes)\n", o.input.c_str(), o.out.c_str(), html.size());
}

}  // namespace

void register_report(CLI::App& root) {
  const auto [cmd, o] = add_command(
      root, "report", "One self-contained HTML page of batch results, compare or register JSON",
      run_report);
  cmd->add_option("INPUT", o->input,
                  "batch's results CSV, or the JSON of compare --json or register --json")
      ->required();
  cmd->add_option("--out", o->out, "HTML file to write")->required();
}

}  // namespace fruitmesh::cli
