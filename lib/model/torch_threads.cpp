// Layer model: the owner of LibTorch's process-wide settings, linked into every binary that links
// LibTorch (smartway_use_torch, cmake/SmartwayHelpers.cmake), while core and the layers without
// networks never load LibTorch:
// - LibTorch's intra-op pool is core's thread-count sink, so `--threads` / `threads:` reach it.
// - Freed tensor memory stays in the heap (model/torch_threads.h).
#include "model/torch_threads.h"

#include <ATen/Parallel.h>
#include <malloc.h>

#include <cstdlib>
#include <cstring>

#include "core/run.h"

namespace smartway::model {
namespace {
int applyTorchThreads(int threads) {
  at::set_num_threads(threads);
  return at::get_num_threads();
}

// A user's own glibc malloc settings win over ours.
bool userSetMalloc() {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  return (tunables && std::strstr(tunables, "malloc")) || std::getenv("MALLOC_MMAP_THRESHOLD_") ||
         std::getenv("MALLOC_TRIM_THRESHOLD_");
}

bool keep_freed_memory = false;

struct Registrar {
  Registrar() {
    core::setThreadCountSink(&applyTorchThreads);
    if (!userSetMalloc())
      keep_freed_memory = mallopt(M_MMAP_THRESHOLD, kTensorMmapThresholdBytes) == 1 &&
                          mallopt(M_TRIM_THRESHOLD, kTensorTrimThresholdBytes) == 1;
  }
} const registrar;
}  // namespace

bool keepsFreedTensorMemory() { return keep_freed_memory; }

}  // namespace smartway::model
