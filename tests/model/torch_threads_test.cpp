#include <ATen/Parallel.h>
#include <gtest/gtest.h>

#include "core/run.h"

namespace smartway::model {
namespace {

// Linked into every torch binary: core's thread count reaches LibTorch's intra-op pool.
TEST(TorchThreads, TheRunsThreadCountReachesLibTorch) {
  EXPECT_EQ(core::applyThreadCount(2), 2);
  EXPECT_EQ(at::get_num_threads(), 2);
  EXPECT_EQ(core::applyThreadCount(1), 1);
  EXPECT_EQ(at::get_num_threads(), 1);
}

}  // namespace
}  // namespace smartway::model
