#pragma once
// Layer train: feature cache, losses, the training loop, validation, baselines, data parallel.
// Never renders a scene or navigates.
//
// The waypoint training loss (docs/reference.md sections 4 and 5):
//   L = MSE(logits, target) with CWP's normalisation (summed, divided by batch and by 120)
//     + occupancy_weight x BCE-with-logits(logits, M) against the occupancy mask M (1 = free):
//       `all` averages over every cell (SmartWay), `blocked` over the cells M marks blocked only,
//       `none` drops the term. Both parts are returned separately for the logs.
#include <torch/types.h>  // LossParts holds tensors
#include <string>

#include "core/enum_names.h"

namespace smartway::core {
class ConfigSection;
}

namespace smartway::train {

enum class OccupancyLoss { kAll, kBlocked, kNone };
inline constexpr core::EnumName<OccupancyLoss> kOccupancyLossNames[] = {
    {OccupancyLoss::kAll, "all"},
    {OccupancyLoss::kBlocked, "blocked"},
    {OccupancyLoss::kNone, "none"},
};

struct LossConfig {
  double occupancy_weight = 0.5;                       ///< lambda of the occupancy BCE, >= 0
  OccupancyLoss occupancy_loss = OccupancyLoss::kAll;  ///< all, blocked, none

  /// Reads `occupancy_weight` and `occupancy_loss` from the train section.
  static LossConfig fromConfig(const core::ConfigSection& section);
  bool active() const { return occupancy_loss != OccupancyLoss::kNone && occupancy_weight != 0; }
};

struct LossParts {
  torch::Tensor mse, occupancy, total;
};

/// The training loss on logits [B, 120, 12], targets [B, 120, 12] and masks M [B, 120, 12].
/// Under data parallelism each rank sees a shard: `global_batch` (samples in the global batch)
/// and `global_blocked` (blocked cells in it) normalise so that the ranks' losses sum to the
/// single-process loss; both default to this batch.
LossParts waypointLoss(const torch::Tensor& logits, const torch::Tensor& target,
                       const torch::Tensor& occupancy, const LossConfig& config,
                       int64_t global_batch = -1, double global_blocked = -1);

}  // namespace smartway::train
