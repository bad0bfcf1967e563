#include "model/parallel.h"

#include <ATen/Parallel.h>
#include <gtest/gtest.h>

#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "testing/support.h"

namespace smartway::model {
namespace {

struct Chunks {
  std::mutex mutex;
  std::set<std::thread::id> threads;
  std::vector<int> visits;
  bool all_in_region = true;
  void run(int64_t begin, int64_t end) {
    const std::lock_guard lock(mutex);
    threads.insert(std::this_thread::get_id());
    all_in_region = all_in_region && at::in_parallel_region();
    for (int64_t i = begin; i < end; ++i) ++visits[i];
  }
};

// What at::parallel_for did not do in our sources: two threads, each index once, and the BLAS
// inside a chunk told it is in a parallel region.
TEST(Parallel, SplitsTheRangeOverLibTorchsThreads) {
  at::set_num_threads(2);
  Chunks chunks;
  chunks.visits.assign(9, 0);
  parallelFor(0, 9, [&](int64_t begin, int64_t end) { chunks.run(begin, end); });
  EXPECT_EQ(chunks.threads.size(), 2u);
  EXPECT_TRUE(chunks.all_in_region);
  EXPECT_EQ(chunks.visits, std::vector<int>(9, 1));
}

TEST(Parallel, RunsOnTheCallerWithOneThreadOrInsideARegion) {
  at::set_num_threads(1);
  Chunks alone;
  alone.visits.assign(4, 0);
  parallelFor(0, 4, [&](int64_t begin, int64_t end) { alone.run(begin, end); });
  EXPECT_EQ(alone.threads, std::set{std::this_thread::get_id()});

  at::set_num_threads(2);
  Chunks nested;
  nested.visits.assign(8, 0);
  parallelFor(0, 2, [&](int64_t outer, int64_t) {
    parallelFor(outer * 4, outer * 4 + 4,
                [&](int64_t begin, int64_t end) { nested.run(begin, end); });
  });
  EXPECT_EQ(nested.threads.size(), 2u);  // one per outer chunk, none added inside
  EXPECT_EQ(nested.visits, std::vector<int>(8, 1));
}

TEST(Parallel, RethrowsTheFirstException) {
  at::set_num_threads(2);
  EXPECT_THROW(parallelFor(0, 2,
                           [](int64_t begin, int64_t) {
                             if (begin == 1) throw std::invalid_argument("chunk 1");
                           }),
               std::invalid_argument);
}

// The pool's idle thread exits (it is gone from /proc within a second), the next region starts
// a new one, and inside a region nothing is released.
TEST(Parallel, ReleaseCallingThreadPoolEndsItsIdleThreads) {
  at::set_num_threads(2);
  const auto noop = [](int64_t, int64_t) {};
  parallelFor(0, 2, noop);
  const size_t with_pool = smartway::testing::processThreads();
  ASSERT_TRUE(releaseCallingThreadPool());
  EXPECT_LT(smartway::testing::processThreadsSettledTo(with_pool - 1), with_pool);

  Chunks again;
  again.visits.assign(2, 0);
  parallelFor(0, 2, [&](int64_t begin, int64_t end) { again.run(begin, end); });
  EXPECT_EQ(again.threads.size(), 2u);

  bool released_inside = true;
  parallelFor(0, 2, [&](int64_t begin, int64_t) {
    if (begin == 0) released_inside = releaseCallingThreadPool();
  });
  EXPECT_FALSE(released_inside);
}

}  // namespace
}  // namespace smartway::model
