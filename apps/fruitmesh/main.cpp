// fruitmesh: the command line. Exit codes (DESIGN.md): 0 success; 2 bad input or usage, with
// one line on stderr starting "fruitmesh: error:"; 1 internal failure.

#include <CLI/CLI.hpp>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <algorithm>
#include <iostream>
#include <new>
#include <string>

#include "commands.hpp"
#include "fruitmesh/core/error.hpp"

namespace {

/// Error messages are one line, whatever the text they quote.
std::string one_line(std::string message) {
  std::replace(message.begin(), message.end(), '\n', ' ');
  std::replace(message.begin(), message.end(), '\r', ' ');
  return message;
}

// glibc hands freed memory back to the system (blocks above 128 KiB are unmapped, the heap's
// free top is trimmed) and takes it back as fresh zero pages, one page fault per 4 KiB. On
// the virtual machines we measure on a fault costs about 10 us, and `batch` over 420 views
// took 29,000 of them, 0.3 ms of each view's median 7.3 ms. The process keeps what it frees
// instead, for its next view: blocks up to 32 MiB (glibc's ceiling for this setting) come
// from the heap, and the heap is trimmed only when 512 MiB at its top are free. Peak memory
// is unchanged; only its return to the system waits for the process to end.
void keep_freed_memory() {
#ifdef __GLIBC__
  constexpr int kMmapThresholdBytes = 32 << 20;
  constexpr int kTrimThresholdBytes = 512 << 20;
  mallopt(M_MMAP_THRESHOLD, kMmapThresholdBytes);
  mallopt(M_TRIM_THRESHOLD, kTrimThresholdBytes);
#endif
}

}  // namespace

int main(int argc, char** argv) {
  keep_freed_memory();
  CLI::App app{"fruitmesh: point clouds of fruit to closed meshes, volumes, weights and poses"};
  app.set_version_flag("--version", std::string("fruitmesh ") + FRUITMESH_VERSION);
  app.require_subcommand(1, 1);
  fruitmesh::cli::register_audit(app);
  fruitmesh::cli::register_convert(app);
  fruitmesh::cli::register_estimate(app);
  fruitmesh::cli::register_batch(app);
  fruitmesh::cli::register_calibrate(app);
  fruitmesh::cli::register_evaluate(app);
  fruitmesh::cli::register_scan(app);
  fruitmesh::cli::register_register(app);
  fruitmesh::cli::register_reconstruct(app);
  fruitmesh::cli::register_compare(app);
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
    std::cerr << "fruitmesh: internal error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "fruitmesh: internal error: " << one_line(e.what()) << "\n";
    return 1;
  }
  return 0;
}
