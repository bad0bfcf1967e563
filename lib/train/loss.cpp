#include "train/loss.h"

#include <torch/torch.h>

#include "core/config.h"

namespace smartway::train {

LossConfig LossConfig::fromConfig(const core::ConfigSection& s) {
  using core::Bounds;
  LossConfig c;
  c.occupancy_weight = s.getDouble("occupancy_weight", c.occupancy_weight, Bounds::atLeast(0));
  c.occupancy_loss = s.getEnum("occupancy_loss", c.occupancy_loss, kOccupancyLossNames);
  return c;
}

LossParts waypointLoss(const torch::Tensor& logits, const torch::Tensor& target,
                       const torch::Tensor& occupancy, const LossConfig& config,
                       int64_t global_batch, double global_blocked) {
  const double b = static_cast<double>(global_batch > 0 ? global_batch : logits.size(0));
  LossParts l;
  l.mse = (logits - target).pow(2).sum() / b / static_cast<double>(logits.size(1));
  if (!config.active()) {
    l.occupancy = torch::zeros({}, logits.options());
  } else {
    const auto bce =
        torch::binary_cross_entropy_with_logits(logits, occupancy, {}, {}, at::Reduction::None);
    if (config.occupancy_loss == OccupancyLoss::kAll) {
      l.occupancy = bce.sum() / (b * static_cast<double>(logits[0].numel()));
    } else {  // only the cells the mask calls blocked: teach "not there" without pushing free cells up
      const auto blocked = 1.0 - occupancy;
      const double count = global_blocked >= 0 ? global_blocked : blocked.sum().item<double>();
      l.occupancy = (bce * blocked).sum() / std::max(1.0, count);
    }
  }
  l.total = l.mse + config.occupancy_weight * l.occupancy;
  return l;
}

}  // namespace smartway::train
