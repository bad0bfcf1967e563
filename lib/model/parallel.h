#pragma once
// Layer model: encoders, fusion, transformer, NMS, weight import, checkpoints (LibTorch). Never
// touches the simulator, datasets or any file other than weights and checkpoints.
//
// Work split over LibTorch's intra-op threads, for loops of our own around LibTorch operators.
// Why not at::parallel_for: in a LibTorch built on OpenMP (Debian's is), at::parallel_for is a
// header template whose `#pragma omp parallel` takes effect only where the including source is
// compiled with OpenMP against LibTorch's runtime (libgomp). Ours are not (clang's OpenMP runtime
// is libomp), so at::parallel_for ran the whole range on the calling thread, and every GEMM in
// it spread itself over the threads instead: DINOv2's per-head attention at two threads took
// 0.28-0.40 s a panorama that way, 0.22-0.29 s split (README "Benchmarks").
#include <cstdint>
#include <functional>

namespace smartway::model {

/// Runs fn(chunk_begin, chunk_end) over [begin, end) in contiguous chunks, one per LibTorch
/// intra-op thread (as at::parallel_for with grain 1), and returns when all are done; the first
/// exception thrown in a chunk is rethrown here. Inside a chunk at::in_parallel_region() is true,
/// so LibTorch's operators, and the BLAS under them, run on that chunk's thread alone. Runs on the
/// calling thread with one thread, one item, or when already inside such a region.
void parallelFor(int64_t begin, int64_t end, const std::function<void(int64_t, int64_t)>& fn);

/// Lets the calling thread's idle intra-op threads exit (libgomp: omp_pause_resource_all with
/// omp_pause_soft); LibTorch starts them again the next time this thread runs an operator on
/// several threads. For a thread that hands its LibTorch work to another (PanoramaPredictor's
/// callers), ours (issue 24): libgomp lets a pool's threads spin between parallel regions only
/// while the process holds no more OpenMP threads than CPUs. One idle pool beside the working one
/// exceeds that on two cores, and every region then starts with a futex wake-up. The depth-only
/// model on a second thread took 80-93 ms a panorama against 65 ms once the first thread's pool
/// was released (2-core AMD EPYC with AVX512_BF16, alternating in one process). Returns whether
/// a pool was released or none was held; false inside a parallel region or without libgomp.
bool releaseCallingThreadPool();

}  // namespace smartway::model
