#include "srq/base/heap.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace srq {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

// After keepFreedHeapMemory() an 8 MB buffer (above glibc's default 128 kB mmap threshold, below
// the raised 32 MB) comes from the heap, not from its own mmap, and freeing it does not shrink
// the heap: the next frame's buffer reuses the pages.
TEST(Heap, FreedFrameBuffersStayInTheHeap) {
#if !defined(__GLIBC__)
  GTEST_SKIP() << "glibc only";
#else
  if (kSanitized) {
    GTEST_SKIP() << "the address sanitizer brings its own allocator";
  }
  keepFreedHeapMemory();
  constexpr std::size_t kBytes = 8U << 20U;
  const struct mallinfo2 before = mallinfo2();
  // NOLINTNEXTLINE(cppcoreguidelines-no-malloc): the test is about glibc malloc's heap itself
  auto* p = static_cast<char*>(std::malloc(kBytes));
  ASSERT_NE(p, nullptr);
  std::memset(p, 1, kBytes);
  const struct mallinfo2 during = mallinfo2();
  EXPECT_EQ(during.hblkhd, before.hblkhd) << "the buffer got an mmap of its own";
  EXPECT_GE(during.arena, before.arena + kBytes);
  std::free(p);  // NOLINT(cppcoreguidelines-no-malloc): the malloc above, back to glibc's heap
  const struct mallinfo2 after = mallinfo2();
  EXPECT_EQ(after.arena, during.arena) << "the heap was trimmed: the pages went back";
  EXPECT_GE(after.fordblks, kBytes) << "the freed buffer is not free heap for the next one";
#endif
}

}  // namespace
}  // namespace srq
