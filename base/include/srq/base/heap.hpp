#pragma once
// Process-wide allocator settings for srq's executables.

namespace srq {

/// Keeps freed heap memory in the process instead of returning it to the kernel at once.
///
/// Every frame allocates and frees the same megabyte buffers (clouds of ~100k points, 500 x 500
/// rasters, range images, encoded images). glibc serves blocks above its mmap threshold with a
/// fresh mmap and unmaps them on free, and trims the heap top above its trim threshold, so each
/// frame faulted its buffers in again: on the AV2 loop a tenth of the CPU time was page faults,
/// and `srq process --workers 2` ran at ~19 frames/s instead of ~30. Raising both thresholds
/// (mmap 32 MB, glibc's maximum; trim 512 MB) makes the buffers reuse the same pages. The price
/// is that RSS stays near its peak, which for a frame loop is its steady state anyway.
/// Call once at the start of main(), before threads start. A no-op without glibc.
void keepFreedHeapMemory();

}  // namespace srq
