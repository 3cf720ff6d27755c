#include "srq/base/heap.hpp"

#include <cstdlib>  // defines __GLIBC__ on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace srq {

void keepFreedHeapMemory() {
#if defined(__GLIBC__)
  // Setting either threshold stops glibc adjusting the other, so both are set (each alone was
  // slower than the defaults in the measurement above).
  constexpr int kMmapThresholdBytes = 32 * 1024 * 1024;
  constexpr int kTrimThresholdBytes = 512 * 1024 * 1024;
  mallopt(M_MMAP_THRESHOLD, kMmapThresholdBytes);
  mallopt(M_TRIM_THRESHOLD, kTrimThresholdBytes);
#endif
}

}  // namespace srq
