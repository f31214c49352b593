// fruitmesh: the command line. Exit codes (docs/cli.md): 0 success; 2 bad input or usage, with
// one line on stderr starting "fruitmesh: error:"; 1 internal failure.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <iostream>
#include <new>
#include <string>

#include "commands.hpp"
#include "fruitmesh/core/error.hpp"
#include "process_memory.hpp"

namespace {

/// Error messages are one line, whatever the text they quote.
std::string one_line(std::string message) {
  std::replace(message.begin(), message.end(), '\n', ' ');
  std::replace(message.begin(), message.end(), '\r', ' ');
  return message;
}

}  // namespace

int main(int argc, char** argv) {
  fruitmesh::set_process_memory_policy();  // every command reads and frees views in a loop
  CLI::App app{"fruitmesh: point clouds of fruit to closed meshes, volumes, weights and poses"};
  app.set_version_flag("--version", std::string("fruitmesh ") + FRUITMESH_VERSION);
  app.require_subcommand(1, 1);
  fruitmesh::cli::register_audit(app);
  fruitmesh::cli::register_convert(app);
  fruitmesh::cli::register_estimate(app);
  fruitmesh::cli::register_batch(app);
  fruitmesh::cli::register_merge(app);
  fruitmesh::cli::register_calibrate(app);
  fruitmesh::cli::register_evaluate(app);
  fruitmesh::cli::register_scan(app);
  fruitmesh::cli::register_register(app);
  fruitmesh::cli::register_reconstruct(app);
  fruitmesh::cli::register_compare(app);
  fruitmesh::cli::register_grade(app);
  fruitmesh::cli::register_train_maturity(app);
  fruitmesh::cli::register_sort(app);
  fruitmesh::cli::register_report(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help and --version
    std::cerr << "fruitmesh: error: " << one_line(e.what()) << "\n";
    return 2;
  } catch (const fruitmesh::Error& e) {
    std::cerr << "fruitmesh: error: " << one_line(e.what()) << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    // An input too large for the memory the process may use is the input's fault, not ours.
    std::cerr << "fruitmesh: error: out of memory: the input needs more than this process may "
                 "allocate (ulimit -v, a cgroup's memory.max)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "fruitmesh: internal error: " << one_line(e.what()) << "\n";
    return 1;
  }
  return 0;
}
