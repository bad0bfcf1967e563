// Layer model: the owner of LibTorch. Registers LibTorch's intra-op pool as core's thread-count
// sink, so `--threads` / `threads:` reach it in every binary that links LibTorch (this object is
// linked into each of them by smartway_use_torch, cmake/SmartwayHelpers.cmake), while core and
// the layers without networks never load LibTorch.
#include <ATen/Parallel.h>

#include "core/run.h"

namespace smartway::model {
namespace {
int applyTorchThreads(int threads) {
  at::set_num_threads(threads);
  return at::get_num_threads();
}
struct Registrar {
  Registrar() { core::setThreadCountSink(&applyTorchThreads); }
} const registrar;
}  // namespace
}  // namespace smartway::model
