#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// Freed large buffers stay in the heap. The hot loops allocate and free buffers of 0.1-32 MB
// over and over: a panorama's 12 images, every layer's activations in the encoders. With
// glibc's defaults each of them is mmapped and unmapped (the threshold only adapts after a free,
// and the heap top is trimmed back to the OS), so every one page-faults in again and is zeroed
// by the kernel. Keeping them halves the encoders' time here (README "Benchmarks": CWP fp32
// 1.69 -> 0.71 s, SmartWay fp32 1.90 -> 1.23 s a panorama at 2 threads on a 2-core AMD EPYC with
// AVX512_BF16). The cost: a process keeps its peak heap instead of returning it between steps.
//
// All threads share one arena (ours, issue 24). glibc gives each new thread an arena of its own
// heaps (64 MB each), and such a heap is unmapped whole whenever it empties, whatever the trim
// threshold says, so the threads of eval_vln's workers and of LibTorch's pool page-faulted their
// buffers in again step after step. In alternating bench_nav runs on a 2-core AVX2 EPYC
// (SmartWay, no LLM), two workers ran 1.075x and 1.04x one worker's rate with one arena against
// 0.99x and 0.94x with glibc's arenas; MALLOC_ARENA_MAX of the user's own replaces it.
// lib/core/heap.cpp applies it before main in every binary of the project (the app, test and
// bench helpers of cmake/SmartwayHelpers.cmake link it in); GLIBC_TUNABLES malloc settings or
// MALLOC_*_ variables of the user's own replace ours.

namespace smartway::core {

/// Blocks up to this size come from the heap, not from mmap (glibc's maximum on 64-bit).
constexpr int kHeapMmapThresholdBytes = 32 << 20;
/// Free memory at the heap top is returned to the OS only beyond this.
constexpr int kHeapTrimThresholdBytes = 1 << 30;

/// Whether this process runs with the settings above (false where the user set their own, or
/// under a sanitizer's allocator).
bool keepsFreedBuffersInHeap();
/// Whether every thread allocates from the one main arena (false where the user set
/// MALLOC_ARENA_MAX or any malloc setting of their own, or under a sanitizer's allocator).
bool allThreadsShareOneArena();

/// Hands the heap's free pages back to the OS (glibc's malloc_trim). For the end of a one-time
/// phase whose buffers the hot loops will not reuse, such as reading a checkpoint: the policy
/// above would otherwise keep them as the process's peak for the rest of the run. A no-op where
/// glibc's allocator is not the one in use.
void releaseFreedHeap();

}  // namespace smartway::core
