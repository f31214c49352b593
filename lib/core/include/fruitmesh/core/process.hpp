#pragma once
/// \file
/// Process-wide settings the command line and the benchmarks share.

namespace fruitmesh {

/// Makes the C library keep the memory the process frees, for its next use, instead of handing
/// it back to the system and taking it back as fresh zero pages (one page fault per 4 KiB; on
/// the virtual machines we measure on a fault costs about 10 us, and `batch` over 420 views
/// took 29,000 of them, 0.3 ms of each view's median). Blocks up to 32 MiB (glibc's ceiling
/// for this setting) come from the heap, and the heap is trimmed only when 512 MiB at its top
/// are free. One thread's peak is unchanged, but what it frees stays in its own arena until
/// the process ends, so a parallel `batch` can hold the sum of its threads' peaks. Does
/// nothing outside glibc.
void keep_freed_memory();

}  // namespace fruitmesh
