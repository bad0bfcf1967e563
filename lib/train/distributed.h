#pragma once
// Layer train: feature cache, losses, the training loop, validation, baselines, data parallel.
// Never renders a scene or navigates.
//
// Data-parallel training over c10d's ProcessGroupGloo (CPU; a CUDA build of LibTorch could use
// NCCL the same way). Every rank holds the whole model, takes its shard of each global batch,
// and the gradients are summed across ranks before the optimizer step; losses are normalised
// by the global batch, so N processes compute exactly what one process with the same global
// batch computes.
//
// Rendezvous: `file:///path` (a FileStore on a shared filesystem, e.g. one machine) or
// `tcp://host:port` (a TCPStore served by rank 0) for several machines.
#include <memory>
#include <string>
#include <vector>

namespace at {
class Tensor;  // torch::Tensor is at::Tensor (a using-declaration in torch)
}
namespace torch {
using at::Tensor;
}

namespace smartway::train {

class Distributed {
 public:
  /// A single process (no communication).
  Distributed() = default;
  /// Joins the group; rank in [0, world).
  Distributed(int rank, int world, const std::string& store_url);
  ~Distributed();

  int rank() const { return rank_; }
  int world() const { return world_; }
  bool active() const { return world_ > 1; }
  bool leader() const { return rank_ == 0; }

  /// In-place sum over ranks of each tensor (one flattened buffer, one collective).
  void allreduceSum(const std::vector<torch::Tensor>& tensors) const;
  void barrier() const;

 private:
  int rank_ = 0, world_ = 1;
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

/// Runs `argv` again as `world` child processes with `--rank i --world N --store file://...`
/// appended and waits for all; returns the worst exit code (2 for bad input wins over 1).
int launchLocalWorkers(int argc, char** argv, int world, const std::string& store_path);

}  // namespace smartway::train
