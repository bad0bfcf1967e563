#include "core/heap.h"

#include <gtest/gtest.h>
#include <malloc.h>

#include <vector>

namespace smartway::core {
namespace {

// A freed 20 MB block (a layer's activations, a panorama's images) stays in the heap for the
// next one instead of going back to the OS, so the next allocation does not page-fault it in.
TEST(Heap, FreedLargeBuffersStayInTheHeap) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's allocator replaces glibc's";
#endif
  ASSERT_TRUE(keepsFreedBuffersInHeap());  // the test runs without GLIBC_TUNABLES of its own
  const size_t bytes = 20u << 20;
  const auto free_before = mallinfo2().fordblks;
  { std::vector<char> block(bytes, 1); }
  EXPECT_GE(mallinfo2().fordblks, free_before + bytes / 2);
}

}  // namespace
}  // namespace smartway::core
