#pragma once
// Layer model: LibTorch's process-wide settings (lib/model/torch_threads.cpp, linked into every
// binary that links LibTorch).
//
// Freed tensor memory stays in the heap. A forward pass allocates and frees activations of
// 1-32 MB per layer; with glibc's defaults they are mmapped and unmapped each time (the
// threshold only adapts after a free, and the heap top is trimmed back to the OS), so every layer
// page-faults its output in again. Keeping them halves the encoders' time here (README
// "Performance": CWP fp32 1.69 -> 0.79 s, SmartWay fp32 1.90 -> 1.23 s a panorama, bench_model at
// 2 threads on a 2-core AMD EPYC with AVX512_BF16). The cost: the process keeps its peak heap
// instead of returning it between steps. GLIBC_TUNABLES malloc settings or MALLOC_*_ env vars
// of the user's own replace ours.
#include <cstddef>

namespace smartway::model {

/// Blocks up to this size come from the heap, not from mmap (glibc's maximum on 64-bit).
constexpr int kTensorMmapThresholdBytes = 32 << 20;
/// Free memory at the heap top is returned to the OS only beyond this.
constexpr int kTensorTrimThresholdBytes = 1 << 30;

/// Whether this process runs with the settings above (false where the user set their own).
bool keepsFreedTensorMemory();

}  // namespace smartway::model
