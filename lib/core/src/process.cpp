#include "fruitmesh/core/process.hpp"

#include <cstdlib>  // any C library header defines __GLIBC__ under glibc

#ifdef __GLIBC__
#include <malloc.h>
#endif

namespace fruitmesh {

void keep_freed_memory() {
#ifdef __GLIBC__
  constexpr int kMmapThresholdBytes = 32 << 20;
  constexpr int kTrimThresholdBytes = 512 << 20;
  mallopt(M_MMAP_THRESHOLD, kMmapThresholdBytes);
  mallopt(M_TRIM_THRESHOLD, kTrimThresholdBytes);
#endif
}

}  // namespace fruitmesh
