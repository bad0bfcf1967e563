#include "train/loss.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

namespace smartway::train {
namespace {

TEST(Loss, LossIsCwpNormalisedMsePlusOccupancyBce) {
  LossConfig c;
  const auto logits = torch::zeros({2, 120, 12});
  const auto target = torch::full({2, 120, 12}, 1.0);
  const auto occ = torch::ones({2, 120, 12});
  auto l = waypointLoss(logits, target, occ, c);
  EXPECT_NEAR(l.mse.item<double>(), 2 * 1440.0 / 2 / 120, 1e-6);  // summed, / batch, / 120 = 12
  EXPECT_NEAR(l.occupancy.item<double>(), std::log(2.0), 1e-6);   // BCE of logit 0
  EXPECT_NEAR(l.total.item<double>(), 12 + 0.5 * std::log(2.0), 1e-5);
  c.occupancy_loss = OccupancyLoss::kBlocked;
  auto half = occ.clone();
  half.index_put_({0}, 0.0);  // sample 0 all blocked
  l = waypointLoss(logits, target, half, c);
  EXPECT_NEAR(l.occupancy.item<double>(), std::log(2.0), 1e-6);  // mean over blocked cells only
  c.occupancy_loss = OccupancyLoss::kNone;
  EXPECT_EQ(waypointLoss(logits, target, occ, c).occupancy.item<double>(), 0.0);
}

}  // namespace
}  // namespace smartway::train
