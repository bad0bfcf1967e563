#include <ATen/Parallel.h>
#include <gtest/gtest.h>

#include <malloc.h>

#include <vector>

#include "core/run.h"
#include "model/torch_threads.h"

namespace smartway::model {
namespace {

// Linked into every torch binary: core's thread count reaches LibTorch's intra-op pool.
TEST(TorchThreads, TheRunsThreadCountReachesLibTorch) {
  EXPECT_EQ(core::applyThreadCount(2), 2);
  EXPECT_EQ(at::get_num_threads(), 2);
  EXPECT_EQ(core::applyThreadCount(1), 1);
  EXPECT_EQ(at::get_num_threads(), 1);
}

// A freed 20 MB block (a layer's activations) stays in the heap for the next layer instead of
// going back to the OS, so the next allocation does not page-fault it in again.
TEST(TorchThreads, FreedTensorSizedBlocksStayInTheHeap) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's allocator replaces glibc's";
#endif
  ASSERT_TRUE(keepsFreedTensorMemory());  // the test runs without GLIBC_TUNABLES of its own
  const size_t bytes = 20u << 20;
  const auto free_before = mallinfo2().fordblks;
  { std::vector<char> block(bytes, 1); }
  EXPECT_GE(mallinfo2().fordblks, free_before + bytes / 2);
}

}  // namespace
}  // namespace smartway::model
