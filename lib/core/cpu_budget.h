#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// One process's cores, shared by threads that compute in bursts and wait in between (eval_vln:
// workers render, the predictor service encodes, and every one of them waits for an LLM). Each
// burst holds a lease on as many cores as it keeps busy, so the bursts that run at one time never
// ask for more cores than there are. Without it, eight workers' renders preempted the service's
// OpenMP team mid-region, its threads spun at barriers, and a step cost twice the CPU of a
// one-worker run (issue 24).
//
// Requests are served by priority, then first come, first served: a burst that needs every core
// (the service's batch) is not starved by a stream of one-core renders of its priority, and
// one-core bursts behind it wait. Priorities let a caller finish work it started before it starts
// new work (eval_vln: a step's candidate images before the next step's panorama, so workers leave
// for the LLM early and their waits overlap the others' compute).
// A thread must not ask for a lease while it holds one (it could wait on itself).
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <vector>

namespace smartway::core {

class CpuBudget {
 public:
  /// `cores`: how many may compute at once, [1, 1024].
  explicit CpuBudget(int cores);
  CpuBudget(const CpuBudget&) = delete;
  CpuBudget& operator=(const CpuBudget&) = delete;

  /// Cores held until it is destroyed or moved from. An empty lease holds none.
  class Lease {
   public:
    Lease() = default;
    Lease(Lease&& other) noexcept;
    Lease& operator=(Lease&& other) noexcept;
    ~Lease();
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    int cores() const { return cores_; }

   private:
    friend class CpuBudget;
    Lease(CpuBudget* budget, int cores) : budget_(budget), cores_(cores) {}
    void release();
    CpuBudget* budget_ = nullptr;
    int cores_ = 0;
  };

  /// Blocks until `cores` (clamped to [1, this->cores()]) are free and every request of a
  /// higher `priority`, and every earlier one of the same, was served.
  [[nodiscard]] Lease acquire(int cores, int priority = 0);
  /// `budget->acquire(cores, priority)`, or an empty lease where there is no budget (null).
  [[nodiscard]] static Lease acquireFrom(CpuBudget* budget, int cores, int priority = 0);

  int cores() const { return cores_; }
  /// Cores no lease holds now.
  int freeCores() const;
  /// Requests waiting for their cores now.
  int waiting() const;

 private:
  struct Request {
    int priority;
    uint64_t ticket;
  };
  void release(int cores);
  bool isNext(uint64_t ticket) const;  // under mutex_

  const int cores_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  int free_;
  uint64_t next_ticket_ = 0;
  std::vector<Request> waiting_;  // a handful at most: a scan beats a heap
};

}  // namespace smartway::core
