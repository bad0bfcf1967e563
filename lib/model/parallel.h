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

}  // namespace smartway::model
