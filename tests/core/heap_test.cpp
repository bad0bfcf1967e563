#include "core/heap.h"

#include <gtest/gtest.h>
#include <malloc.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include "testing/support.h"

namespace smartway::core {
namespace {

// A freed 20 MB block (a layer's activations, a panorama's images) stays in the heap for the
// next one instead of going back to the OS, so the next allocation does not page-fault it in.
TEST(Heap, FreedLargeBuffersStayInTheHeap) {
#if defined(SMARTWAY_TEST_ASAN)
  GTEST_SKIP() << "AddressSanitizer's allocator replaces glibc's";
#endif
  ASSERT_TRUE(keepsFreedBuffersInHeap());  // the test runs without GLIBC_TUNABLES of its own
  const size_t bytes = 20u << 20;
  const auto free_before = mallinfo2().fordblks;
  {
    std::vector<char> block(bytes, 1);
    // clang may drop an allocation nothing reads (C++14 lets it): keep this one.
    asm volatile("" : : "r"(block.data()) : "memory");
  }
  EXPECT_GE(mallinfo2().fordblks, free_before + bytes / 2);
}

// A thread's allocations come from the main arena: malloc_info lists one heap, where glibc's
// default gives the thread an arena of its own (a second heap in the list).
TEST(Heap, ThreadsAllocateFromTheOneMainArena) {
#if defined(SMARTWAY_TEST_ASAN)
  GTEST_SKIP() << "AddressSanitizer's allocator replaces glibc's";
#endif
  ASSERT_TRUE(allThreadsShareOneArena());
  std::thread([] {
    std::vector<char> block(1u << 20, 1);
    char* buffer = nullptr;
    size_t size = 0;
    FILE* report = open_memstream(&buffer, &size);
    ASSERT_NE(report, nullptr);
    ASSERT_EQ(malloc_info(0, report), 0);
    std::fclose(report);
    const std::string xml(buffer, size);
    std::free(buffer);
    EXPECT_NE(xml.find("<heap nr=\"0\">"), std::string::npos) << xml;
    EXPECT_EQ(xml.find("<heap nr=\"1\">"), std::string::npos) << xml;
  }).join();
}

// After a one-time load (a checkpoint's tensors), its freed blocks leave the process's RSS,
// where the policy above alone keeps them: a block still in use above them keeps the heap top
// from being trimmed, as a run's model does.
TEST(Heap, ReleaseFreedHeapHandsFreedBlocksBackToTheOs) {
#if defined(SMARTWAY_TEST_ASAN)
  GTEST_SKIP() << "AddressSanitizer's allocator replaces glibc's";
#endif
  ASSERT_TRUE(keepsFreedBuffersInHeap());
  constexpr size_t kBlock = 8u << 20, kBlocks = 8;  // 64 MB below the mmap threshold
  std::vector<std::vector<char>> blocks;
  for (size_t i = 0; i < kBlocks; ++i) blocks.emplace_back(kBlock, 1);
  std::vector<char> above(1u << 20, 1);  // allocated after them: the heap top stays in use
  asm volatile("" : : "r"(above.data()) : "memory");
  blocks.clear();
  const long kept = smartway::testing::residentKb();
  releaseFreedHeap();
  const long released = smartway::testing::residentKb();
  ASSERT_GT(kept, 0);
  EXPECT_LT(released, kept - 48 * 1024) << kept << " kB before, " << released << " kB after";
}

}  // namespace
}  // namespace smartway::core
