#include "model/checkpoint.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/config.h"
#include "core/errors.h"
#include "model/weights.h"
#include "testing/support.h"

namespace smartway::model {
namespace {
namespace fs = std::filesystem;

WaypointModelConfig depthOnly() {
  const auto cfg = core::Config::fromString("rgb_encoder: none\nfusion: depth_only\nrandom_init: true\n");
  return WaypointModelConfig::fromConfig(cfg.root());
}

TEST(Checkpoint, RoundTripRebuildsTheTrainedModel) {
  smartway::testing::TempDir dir;
  auto trained = buildSeededModel(depthOnly(), 7);
  for (auto& p : trained->predictor()->parameters()) p.data().uniform_(-0.1, 0.1);
  Checkpoint c{"rgb_encoder: none\nfusion: depth_only\nrandom_init: true\n", 4, stateDict(*trained->predictor()),
               "optimizer bytes", encoderWeightsHash(*trained), "{}", 1.5, 7};
  saveCheckpoint(dir / "c.pt", c);
  const auto back = loadCheckpoint(dir / "c.pt");
  EXPECT_EQ(back.epoch, 4);
  EXPECT_EQ(back.optimizer_state, "optimizer bytes");
  EXPECT_EQ(back.best_value, 1.5);
  auto model = modelFromCheckpoint(back);
  const ViewFeatures f{torch::Tensor(), torch::randn({12, 128, 4, 4})};
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(torch::equal(model->predict(f), trained->predict(f)));
  // Re-seeded random encoders hash the same; other seeds do not, and are refused.
  c.seed = 8;
  saveCheckpoint(dir / "other_seed.pt", c);
  EXPECT_THROW(modelFromCheckpoint(loadCheckpoint(dir / "other_seed.pt")), core::InputError);
}

TEST(Checkpoint, JunkAndOtherArchitecturesAreRejected) {
  smartway::testing::TempDir dir;
  auto trained = buildSeededModel(depthOnly(), 7);
  WaypointPredictor other(PredictorOptions().fusion(Fusion::kCrossAttention).rgb_feature_dim(384));
  EXPECT_THROW(loadStateDict(*other, stateDict(*trained->predictor())), core::InputError);
  smartway::testing::writeText(dir / "junk.pt", "junk");
  EXPECT_THROW(loadCheckpoint(dir / "junk.pt"), core::InputError);
  EXPECT_THROW(loadCheckpoint(dir / "missing.pt"), core::InputError);
}


}  // namespace
}  // namespace smartway::model
