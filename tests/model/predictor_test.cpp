#include "model/predictor.h"

#include <gtest/gtest.h>

#include "core/errors.h"
#include "model/weights.h"
#include "parity.h"

namespace smartway::model {
namespace {

// The sizes make_parity.py uses: small hidden size, the real head count and layout.
PredictorOptions small(Fusion fusion, int64_t rgb_dim) {
  return PredictorOptions().fusion(fusion).rgb_feature_dim(rgb_dim).hidden(96).ffn(384);
}

torch::Tensor run(WaypointPredictor& p, const std::map<std::string, torch::Tensor>& io) {
  p->eval();
  torch::NoGradGuard no_grad;
  return p->forward(io.at("input_rgb"), io.at("input_depth"));
}

TEST(Predictor, CwpMatchesPythonReference) {
  const auto dir = parity::files("cwp");
  WaypointPredictor p(small(Fusion::kCwp, 32 * 7 * 7));
  loadStateDict(*p, dir / "cwp_weights.pt");
  const auto out = run(p, parity::io("cwp"));
  EXPECT_EQ(out.sizes(), (std::vector<int64_t>{2, 120, 12}));
  EXPECT_LT(parity::maxAbsDiff(out, parity::io("cwp").at("output")), 1e-4);
}

TEST(Predictor, CwpCheckpointRoundTripThroughExportScript) {
  const auto dir = parity::files("cwp");
  const auto r = smartway::testing::runCommand(
      smartway::testing::python() + " scripts/export_weights.py " +
      (dir / "cwp_checkpoint.pth").string() + " " + (dir / "cwp_export.pt").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  WaypointPredictor p(small(Fusion::kCwp, 32 * 7 * 7));
  loadStateDict(*p,
                dir / "cwp_export.pt");  // {'predictor': {'state_dict'}} with 'module.' prefixes
  EXPECT_LT(parity::maxAbsDiff(run(p, parity::io("cwp")), parity::io("cwp").at("output")), 1e-4);
}

TEST(Predictor, SmartwayCrossAttentionMatchesAndNamesItsUnusedKeys) {
  const auto dir = parity::files("cross_attention");
  WaypointPredictor p(small(Fusion::kCrossAttention, 384));
  // Strict loading refuses the 12 keys SmartWay's forward never uses...
  try {
    loadStateDict(*p, dir / "cross_attention_weights.pt");
    FAIL() << "expected unexpected keys";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("visual_merge.0.weight"), std::string::npos) << e.what();
  }
  // ...and accepts them by name.
  const auto report =
      loadStateDict(*p, dir / "cross_attention_weights.pt", {"", smartwayUnusedKeys()});
  EXPECT_EQ(report.ignored.size(), 12u);
  EXPECT_LT(parity::maxAbsDiff(run(p, parity::io("cross_attention")),
                               parity::io("cross_attention").at("output")),
            1e-4);
}

TEST(Predictor, DepthOnlyMatchesPythonReference) {
  const auto dir = parity::files("depth_only");
  WaypointPredictor p(small(Fusion::kDepthOnly, 1));
  loadStateDict(*p, dir / "depth_only_weights.pt");
  EXPECT_LT(
      parity::maxAbsDiff(run(p, parity::io("depth_only")), parity::io("depth_only").at("output")),
      1e-4);
}

TEST(Predictor, FullSizeShapesAndParameterNames) {
  WaypointPredictor p(PredictorOptions().fusion(Fusion::kCrossAttention).rgb_feature_dim(384));
  p->eval();
  torch::NoGradGuard no_grad;
  const auto out = p->forward(torch::randn({12, 384}), torch::randn({12, 128, 4, 4}));
  EXPECT_EQ(out.sizes(), (std::vector<int64_t>{1, 120, 12}));
  const auto names = stateDict(*p);
  EXPECT_TRUE(names.count("pre_fuse.multihead_attn.in_proj_weight"));
  EXPECT_EQ(names.at("pre_fuse.multihead_attn.in_proj_weight").sizes(),
            (std::vector<int64_t>{2304, 768}));
  EXPECT_TRUE(names.count("waypoint_TRM.bert.encoder.layer.1.attention.self.query.weight"));
  EXPECT_TRUE(names.count("vis_classifier.2.weight"));
}

TEST(Predictor, ViewMaskIsCircularNeighbours) {
  const auto m = viewAttentionMask(12, 1).view({12, 12});
  EXPECT_EQ(m[0][11].item<float>(), 0.f);
  EXPECT_EQ(m[0][1].item<float>(), 0.f);
  EXPECT_EQ(m[0][2].item<float>(), -10000.f);
  EXPECT_EQ(m[5][5].item<float>(), 0.f);
}

TEST(Predictor, WrongFeatureShapesAreClearErrors) {
  WaypointPredictor p(small(Fusion::kCwp, 32 * 7 * 7));
  EXPECT_THROW(p->forward(torch::randn({12, 32, 7, 7}), torch::randn({11, 128, 4, 4})), c10::Error);
  EXPECT_THROW(p->forward(torch::randn({12, 16, 7, 7}), torch::randn({12, 128, 4, 4})), c10::Error);
}

TEST(Predictor, FusionNamesRoundTrip) {
  for (const auto& name : core::enumNames(kFusionNames))
    EXPECT_EQ(fusionName(*core::enumFromName(kFusionNames, name)), name);
  EXPECT_FALSE(core::enumFromName(kFusionNames, "concat").has_value());
}

TEST(Predictor, ShapeMismatchedWeightsAreNamed) {
  const auto dir = parity::files("depth_only");
  WaypointPredictor p(
      PredictorOptions().fusion(Fusion::kDepthOnly));  // hidden 768 against a 96-wide file
  try {
    loadStateDict(*p, dir / "depth_only_weights.pt");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("shape mismatches: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("visual_fc_depth.1.weight"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace smartway::model
