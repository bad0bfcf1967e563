#include "core/cpu_budget.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace smartway::core {
namespace {
using namespace std::chrono_literals;

void waitUntil(const std::function<bool()>& done) {
  for (int i = 0; i < 2000 && !done(); ++i) std::this_thread::sleep_for(1ms);
  ASSERT_TRUE(done());
}

TEST(CpuBudget, LeasesNeverHoldMoreCoresThanThereAre) {
  CpuBudget budget(3);
  std::atomic<int> busy{0}, most{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 20; ++i) {
        const auto lease = budget.acquire(1 + (t + i) % 2);
        const int now = busy += lease.cores();
        for (int m = most; now > m && !most.compare_exchange_weak(m, now);) {
        }
        std::this_thread::sleep_for(200us);
        busy -= lease.cores();
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_LE(most.load(), 3);
  EXPECT_GE(most.load(), 2);  // and they do run side by side
  EXPECT_EQ(budget.freeCores(), 3);
  EXPECT_EQ(budget.waiting(), 0);
}

TEST(CpuBudget, AnAllCoreRequestIsNotOvertakenByLaterOneCoreRequests) {
  CpuBudget budget(2);
  auto held = budget.acquire(1);
  std::vector<int> order;
  std::mutex order_mutex;
  auto record = [&](int who) {
    std::lock_guard<std::mutex> lock(order_mutex);
    order.push_back(who);
  };
  std::thread all([&] {
    const auto lease = budget.acquire(2);
    record(2);
  });
  waitUntil([&] { return budget.waiting() == 1; });
  std::thread one([&] {
    const auto lease = budget.acquire(1);  // one core is free, but the all-core request came first
    record(1);
  });
  waitUntil([&] { return budget.waiting() == 2; });
  std::this_thread::sleep_for(20ms);
  EXPECT_EQ(budget.freeCores(), 1);
  EXPECT_TRUE(order.empty());
  held = CpuBudget::Lease();  // releases
  all.join();
  one.join();
  EXPECT_EQ(order, (std::vector<int>{2, 1}));
  EXPECT_EQ(budget.freeCores(), 2);
}

TEST(CpuBudget, AHigherPriorityGoesFirstWhateverItsTurn) {
  CpuBudget budget(1);
  auto held = budget.acquire(1);
  std::vector<int> order;
  std::mutex order_mutex;
  std::vector<std::thread> threads;
  for (const int priority : {0, 0, 2, 1}) {  // queued in this order
    const int before = budget.waiting();
    threads.emplace_back([&, priority] {
      const auto lease = budget.acquire(1, priority);
      std::lock_guard<std::mutex> lock(order_mutex);
      order.push_back(priority);
    });
    waitUntil([&] { return budget.waiting() == before + 1; });
  }
  held = CpuBudget::Lease();
  for (auto& t : threads) t.join();
  EXPECT_EQ(order, (std::vector<int>{2, 1, 0, 0}));
}

TEST(CpuBudget, RequestsAreClampedAndLeasesMove) {
  CpuBudget budget(2);
  {
    auto a = budget.acquire(0);
    EXPECT_EQ(a.cores(), 1);
    auto b = std::move(a);
    // The moved-from lease is empty (what the test checks):
    // NOLINTNEXTLINE(bugprone-use-after-move,clang-analyzer-cplusplus.Move)
    EXPECT_EQ(a.cores(), 0);
    EXPECT_EQ(b.cores(), 1);
    EXPECT_EQ(budget.freeCores(), 1);
  }
  EXPECT_EQ(budget.freeCores(), 2);
  EXPECT_EQ(budget.acquire(99).cores(), 2);
  EXPECT_EQ(CpuBudget::acquireFrom(nullptr, 4).cores(), 0);
  EXPECT_EQ(CpuBudget::acquireFrom(&budget, 4).cores(), 2);
  EXPECT_THROW(CpuBudget(0), std::invalid_argument);
  EXPECT_THROW(CpuBudget(1025), std::invalid_argument);
}

}  // namespace
}  // namespace smartway::core
