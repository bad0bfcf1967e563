// Linked as an object into every executable (cmake/SmartwayHelpers.cmake): the heap policy of
// core/heap.h, set before main.
#include "core/heap.h"

#include <malloc.h>

#include <cstdlib>
#include <cstring>

namespace smartway::core {
namespace {
// A user's own glibc malloc settings win over ours.
bool userSetMalloc() {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  return (tunables && std::strstr(tunables, "malloc")) || std::getenv("MALLOC_MMAP_THRESHOLD_") ||
         std::getenv("MALLOC_TRIM_THRESHOLD_");
}

bool applied = false;
bool one_arena = false;

struct HeapPolicy {
  HeapPolicy() {
    if (userSetMalloc()) return;
    applied = mallopt(M_MMAP_THRESHOLD, kHeapMmapThresholdBytes) == 1 &&
              mallopt(M_TRIM_THRESHOLD, kHeapTrimThresholdBytes) == 1;
    if (!std::getenv("MALLOC_ARENA_MAX")) one_arena = mallopt(M_ARENA_MAX, 1) == 1;
  }
} const policy;
}  // namespace

bool keepsFreedBuffersInHeap() { return applied; }
bool allThreadsShareOneArena() { return one_arena; }

void releaseFreedHeap() { malloc_trim(0); }

}  // namespace smartway::core
