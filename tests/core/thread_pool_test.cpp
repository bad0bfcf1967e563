#include "core/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace smartway::core {
namespace {

TEST(ThreadPool, EveryIndexRunsExactlyOnce) {
  ThreadPool pool(3);
  EXPECT_EQ(pool.size(), 3);
  std::vector<std::atomic<int>> hits(1000);
  for (int round = 0; round < 5; ++round)
    pool.parallelFor(1000, [&](int i) { hits[i]++; });  // reused
  for (const auto& h : hits) ASSERT_EQ(h.load(), 5);
  pool.parallelFor(0, [](int) { FAIL() << "no work for n = 0"; });
}

TEST(ThreadPool, WorkSpreadsOverThreads) {
  ThreadPool pool(2);
  std::mutex m;
  std::set<std::thread::id> ids;
  pool.parallelFor(64, [&](int) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    const std::lock_guard<std::mutex> lock(m);
    ids.insert(std::this_thread::get_id());
  });
  EXPECT_EQ(ids.size(), 2u);
}

TEST(ThreadPool, FirstExceptionIsRethrownAndThePoolStaysUsable) {
  ThreadPool pool(2);
  EXPECT_THROW(pool.parallelFor(100,
                                [](int i) {
                                  if (i == 37) throw std::runtime_error("index 37");
                                }),
               std::runtime_error);
  std::atomic<int> sum{0};
  pool.parallelFor(10, [&](int i) { sum += i; });
  EXPECT_EQ(sum.load(), 45);
}

TEST(ThreadPool, ConcurrentAndNestedCallersAllFinish) {
  ThreadPool pool(2);
  std::atomic<int> sum{0};
  std::vector<std::thread> callers;
  for (int t = 0; t < 4; ++t)
    callers.emplace_back([&] {
      for (int round = 0; round < 50; ++round) pool.parallelFor(10, [&](int i) { sum += i; });
    });
  for (auto& c : callers) c.join();
  EXPECT_EQ(sum.load(), 4 * 50 * 45);
  // fn itself may call back into the pool (it runs inline then).
  std::atomic<int> inner{0};
  pool.parallelFor(4, [&](int) { pool.parallelFor(3, [&](int) { ++inner; }); });
  EXPECT_EQ(inner.load(), 12);
}

}  // namespace
}  // namespace smartway::core
