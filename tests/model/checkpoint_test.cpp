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


TEST(Checkpoint, AnotherRigIsRefusedUnlessAllowedThenResized) {
  auto model = buildSeededModel(depthOnly(), 7);
  const auto habitat = core::CameraRigConfig::fromConfig(core::Config::fromFile("configs/camera/r2r_habitat.yaml").root());
  const auto turtle = core::CameraRigConfig::fromConfig(core::Config::fromFile("configs/camera/turtlebot4_oakd_pro.yaml").root());
  Checkpoint c;
  c.camera_rig = habitat.toJson();
  const auto same = adaptRig(*model, c, habitat, false);
  EXPECT_FALSE(same.rig_changed || same.resize);
  try {
    adaptRig(*model, c, turtle, false);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("allow_rig_change"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(turtle.name), std::string::npos) << e.what();
  }
  const auto across = adaptRig(*model, c, turtle, true);
  EXPECT_TRUE(across.rig_changed);
  EXPECT_TRUE(across.resize);  // 256 x 160 depth does not give the 4 x 4 grid
  EXPECT_EQ(across.training_rig, habitat.toJson());
  Checkpoint old;  // no recorded rig: judged by sizes alone
  EXPECT_THROW(adaptRig(*model, old, turtle, false), core::InputError);
  EXPECT_FALSE(adaptRig(*model, old, habitat, false).rig_changed);
}

}  // namespace
}  // namespace smartway::model
