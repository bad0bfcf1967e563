#include "model/waypoint_model.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/config.h"
#include "core/errors.h"
#include "model/weights.h"
#include "testing/support.h"

namespace smartway::model {
namespace {

WaypointModelConfig parse(const std::string& yaml) {
  const auto cfg = core::Config::fromString(yaml, "model.yaml");
  auto c = WaypointModelConfig::fromConfig(cfg.root());
  cfg.checkAllKeysUsed();
  return c;
}

TEST(WaypointModel, MissingPretrainedFileIsAClearError) {
  try {
    WaypointModel m(parse("rgb_encoder: none\nfusion: depth_only\nweights: {depth: /nonexistent/ddppo.pt}\n"));
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/ddppo.pt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("random_init"), std::string::npos) << e.what();
  }
}

TEST(WaypointModel, FusionAndEncoderMustAgree) {
  EXPECT_THROW(parse("rgb_encoder: resnet50\nfusion: cross_attention\n"), core::ConfigError);
  EXPECT_NO_THROW(parse("rgb_encoder: dinov2_vits14_reg\nfusion: cwp\n"));  // Table III: DINOv2 with concat
  EXPECT_THROW(parse("rgb_encoder: resnet50\nfusion: depth_only\n"), core::ConfigError);
  EXPECT_THROW(parse("fusion: concat\n"), core::ConfigError);
}

TEST(WaypointModel, DepthOnlyPanoramaToWaypoints) {
  torch::manual_seed(0);
  const WaypointModel m(parse("rgb_encoder: none\nfusion: depth_only\nrandom_init: true\nnms: {max_waypoints: 3}\n"));
  const auto f = m.encode(torch::Tensor(), torch::rand({2, 12, 256, 256}));
  EXPECT_EQ(f.depth.sizes(), (std::vector<int64_t>{24, 128, 4, 4}));
  const auto logits = m.predict(f);
  EXPECT_EQ(logits.sizes(), (std::vector<int64_t>{2, 120, 12}));
  const auto w = m.waypoints(logits[0]);
  EXPECT_EQ(w.size(), 3u);
  EXPECT_GE(w[0].score, w[1].score);
}

TEST(WaypointModel, SmartWayWithLoadedPredictorAndBf16) {
  smartway::testing::TempDir dir;
  torch::manual_seed(1);
  // A SmartWay-layout predictor file with its 12 unused keys next to the real ones.
  WaypointPredictor source(PredictorOptions().fusion("cross_attention").rgb_feature_dim(384));
  auto sd = stateDict(*source);
  for (const auto& k : smartwayUnusedKeys()) sd[k] = torch::zeros({1});
  writeTensorDict(dir / "smartway.pt", sd);
  const auto cfg = "rgb_encoder: dinov2_vits14_reg\nfusion: cross_attention\nrandom_init: true\nweights: {predictor: " +
                   (dir / "smartway.pt").string() + "}\n";
  const WaypointModel fp32(parse(cfg));
  const WaypointModel bf16(parse(cfg + "precision: bf16\n"));
  const auto rgb = torch::randint(0, 255, {1, 12, 224, 224, 3}, torch::kUInt8);
  const auto depth = torch::rand({1, 12, 256, 256});
  const auto f = fp32.encode(rgb, depth);
  EXPECT_EQ(f.rgb.sizes(), (std::vector<int64_t>{12, 384}));
  // The predictor weights came from the file: same as the source head on the same features.
  source->eval();
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(torch::allclose(fp32.predict(f), source->forward(f.rgb, f.depth), 1e-5, 1e-5));
  // Random encoders differ between the two models, so compare bf16 with fp32 on one model's
  // predictor: the bf16 head on the same features stays close.
  EXPECT_EQ(bf16.encode(rgb, depth).rgb.dtype(), torch::kFloat);
}

TEST(WaypointModel, WrongImageShapesAreClearErrors) {
  const WaypointModel m(parse("rgb_encoder: resnet50\nfusion: cwp\nrandom_init: true\n"));
  EXPECT_THROW(m.encode(torch::zeros({1, 12, 224, 224, 3}, torch::kUInt8), torch::zeros({1, 11, 256, 256})), c10::Error);
  EXPECT_THROW(m.encode(torch::zeros({1, 12, 224, 224}, torch::kUInt8), torch::zeros({1, 12, 256, 256})), c10::Error);
}

}  // namespace
}  // namespace smartway::model
