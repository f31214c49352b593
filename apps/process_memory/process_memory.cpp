#include "process_memory.hpp"

#include <cstdlib>  // any C library header defines __GLIBC__ under glibc

#ifdef __GLIBC__
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <vector>
#endif

namespace fruitmesh {

#ifdef __GLIBC__
namespace {

/// Grows the heap by `bytes` in blocks below the mmap threshold (so they come from the heap),
/// frees them (the trim threshold keeps them there), and marks the whole 2 MiB pages of the
/// grown range for transparent huge pages. The blocks' headers are written before the mark, so
/// no huge page is faulted in here.
void reserve_huge_page_heap(std::size_t bytes, std::size_t block) {
  constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;  // x86-64 and arm64, 4 KiB pages
  const auto begin = reinterpret_cast<std::uintptr_t>(sbrk(0));
  std::vector<void*> blocks;
  blocks.reserve(bytes / block + 1);
  for (std::size_t taken = 0; taken < bytes; taken += block) blocks.push_back(std::malloc(block));
  const auto end = reinterpret_cast<std::uintptr_t>(sbrk(0));
  for (void* b : blocks) std::free(b);
  const std::uintptr_t first = (begin + kHugePage - 1) & ~(kHugePage - 1);
  const std::uintptr_t last = end & ~(kHugePage - 1);
  if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
}

}  // namespace
#endif

void set_process_memory_policy() {
#ifdef __GLIBC__
  constexpr int kMmapThresholdBytes = 32 << 20;
  constexpr int kTrimThresholdBytes = 512 << 20;
  mallopt(M_MMAP_THRESHOLD, kMmapThresholdBytes);
  mallopt(M_TRIM_THRESHOLD, kTrimThresholdBytes);
  constexpr std::size_t kHeapReserveBytes = std::size_t{256} << 20;  // below the trim threshold
  reserve_huge_page_heap(kHeapReserveBytes, kMmapThresholdBytes - (1 << 20));
#endif
}

}  // namespace fruitmesh
