#pragma once
/// \file
/// How the command line and the benchmarks use memory. A process-wide choice, so it belongs to
/// the executables, never to a library (docs/architecture.md, "Memory").

namespace fruitmesh {

/// Call first thing in main(). Under glibc:
/// - the memory the process frees is kept for its next use instead of going back to the system
///   and coming back as fresh zero pages: blocks up to 32 MiB (glibc's ceiling for the setting)
///   come from the heap, which is trimmed only when 512 MiB at its top are free;
/// - the heap is grown by 256 MiB at once and marked for transparent huge pages, so what is
///   carved from it later faults in 2 MiB at a time instead of 4 KiB (nothing is touched until
///   used; where the kernel gives no huge pages the mark does nothing).
/// Page faults are what a frame's million-point buffers cost most on virtual machines; the
/// figures are in docs/results.md ("Memory"). A thread other than the main one allocates from
/// its own arena, which neither setting reaches. Does nothing outside glibc.
void set_process_memory_policy();

}  // namespace fruitmesh
