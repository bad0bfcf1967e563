#include "core/thread_pool.h"

namespace smartway::core {

ThreadPool::ThreadPool(int threads) {
  const int n =
      threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  for (int i = 1; i < n; ++i) workers_.emplace_back([this] { workerLoop(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& w : workers_) w.join();
}

void ThreadPool::runJobs() {
  while (true) {
    int i;
    const std::function<void(int)>* job;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (next_ >= job_count_ || error_) return;
      i = next_++;
      job = job_;
    }
    try {
      (*job)(i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
  }
}

void ThreadPool::workerLoop() {
  unsigned seen = 0;
  while (true) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      ++active_;
    }
    runJobs();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      --active_;
    }
    done_.notify_all();
  }
}

void ThreadPool::parallelFor(int n, const std::function<void(int)>& fn) {
  if (n <= 0) return;
  // The workers serve one loop at a time. Another caller (another thread, or fn itself) runs
  // its loop on its own thread instead of waiting: correct, and no core sits idle.
  bool expected = false;
  if (!busy_.compare_exchange_strong(expected, true)) {
    for (int i = 0; i < n; ++i) fn(i);
    return;
  }
  struct Release {
    std::atomic<bool>& flag;
    ~Release() { flag.store(false); }
  } release{busy_};
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &fn;
    job_count_ = n;
    next_ = 0;
    error_ = nullptr;
    ++generation_;
  }
  wake_.notify_all();
  runJobs();
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return active_ == 0 && (next_ >= job_count_ || error_); });
  job_ = nullptr;
  job_count_ = 0;
  if (error_) std::rethrow_exception(error_);
}

}  // namespace smartway::core
