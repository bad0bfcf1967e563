#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// A fixed set of worker threads kept alive between calls: spawning threads per frame costs
// more than rendering the frame (docs/engines.md). parallelFor blocks until every index is done.
//
// Thread safety: parallelFor may be called from several threads at once, and from inside fn.
// The workers serve one loop at a time; a call that finds them busy runs its loop on the
// calling thread (same results, no deadlock).
#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace smartway::core {

class ThreadPool {
 public:
  /// `threads` workers including the calling thread; 0 = all cores.
  explicit ThreadPool(int threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  /// Calls fn(i) for i in [0, n), spread over the workers and the caller (or on the caller
  /// alone while another loop holds the workers).
  /// The first exception thrown by fn is rethrown here after all work stops.
  void parallelFor(int n, const std::function<void(int)>& fn);
  int size() const { return static_cast<int>(workers_.size()) + 1; }

 private:
  void workerLoop();
  void runJobs();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int)>* job_ = nullptr;
  int job_count_ = 0, next_ = 0, active_ = 0;
  unsigned generation_ = 0;
  bool stop_ = false;
  std::atomic<bool> busy_{false};
  std::exception_ptr error_;
};

}  // namespace smartway::core
