#include "model/parallel.h"

#include <ATen/Config.h>
#include <ATen/Parallel.h>

#include <algorithm>
#include <exception>
#include <mutex>

// LibTorch on OpenMP, and this source compiled without it: open libgomp's parallel region the way
// GCC's code for `#pragma omp parallel` does (libgomp's ABI; cmake/SmartwayDeps.cmake links it).
#if AT_PARALLEL_OPENMP && !defined(_OPENMP)
#define SMARTWAY_GOMP_REGION 1
extern "C" {
void GOMP_parallel(void (*fn)(void*), void* data, unsigned num_threads, unsigned flags);
int omp_get_thread_num();
int omp_get_num_threads();
int omp_pause_resource_all(int kind);  // OpenMP 5.0 (libgomp since GCC 10)
}
constexpr int kOmpPauseSoft = 1;  // omp.h's omp_pause_soft
#endif

namespace smartway::model {
namespace {
#if SMARTWAY_GOMP_REGION
struct Region {
  int64_t begin, end;
  const std::function<void(int64_t, int64_t)>* fn;
  std::mutex mutex;
  std::exception_ptr error;
};

void runChunk(void* data) {
  auto& region = *static_cast<Region*>(data);
  const int64_t threads = omp_get_num_threads(), thread = omp_get_thread_num();
  const int64_t chunk = (region.end - region.begin + threads - 1) / threads;
  const int64_t first = region.begin + thread * chunk;
  if (first >= region.end) return;
  try {
    const at::internal::ThreadIdGuard id(static_cast<int>(thread));
    (*region.fn)(first, std::min(region.end, first + chunk));
  } catch (...) {  // an exception must not leave an OpenMP region
    const std::lock_guard lock(region.mutex);
    if (!region.error) region.error = std::current_exception();
  }
}
#endif
}  // namespace

void parallelFor(int64_t begin, int64_t end, const std::function<void(int64_t, int64_t)>& fn) {
  if (begin >= end) return;
#if SMARTWAY_GOMP_REGION
  const int64_t threads = std::min<int64_t>(at::get_num_threads(), end - begin);
  if (threads < 2 || at::in_parallel_region()) {
    fn(begin, end);
    return;
  }
  Region region{begin, end, &fn, {}, {}};
  GOMP_parallel(&runChunk, &region, static_cast<unsigned>(threads), 0);
  if (region.error) std::rethrow_exception(region.error);
#else
  at::parallel_for(begin, end, 1, fn);
#endif
}

bool releaseCallingThreadPool() {
#if SMARTWAY_GOMP_REGION
  return !at::in_parallel_region() && omp_pause_resource_all(kOmpPauseSoft) == 0;
#else
  return false;
#endif
}

}  // namespace smartway::model
