#include "model/torchscript_export.h"

#include <ATen/Parallel.h>
#include <gtest/gtest.h>
#include <torch/script.h>

#include "testing/support.h"

namespace smartway::model {
namespace {

// A SmartWay model with its DINOv2 and DD-PPO encoders, traced at two threads, runs new images
// as the model does, and its graph is the plain operators, not the eager path's attention spread
// over LibTorch's threads (model/encoders.cpp).
TEST(TorchScriptExport, EncodersTracedAtTwoThreadsRunNewImagesLikeTheModel) {
  const int threads_before = at::get_num_threads();
  at::set_num_threads(2);
  WaypointModelConfig config;
  config.random_init = true;
  config.rgb_encoder = RgbEncoder::kDinoV2Vits14Reg;
  config.fusion = Fusion::kCrossAttention;
  torch::manual_seed(3);
  WaypointModel model(config);
  smartway::testing::TempDir dir;
  exportTorchScript(model, /*with_encoders=*/true, dir / "model.pt");
  auto traced = torch::jit::load((dir / "model.pt").string());
  torch::manual_seed(4);
  const auto rgb = torch::randint(0, 255, {1, 12, 224, 224, 3}, torch::kUInt8);
  const auto depth = torch::rand({1, 12, 256, 256});
  torch::NoGradGuard no_grad;
  const auto expected = model.predict(model.encode(rgb, depth));
  const auto got = traced.forward({rgb, depth}).toTensor();
  EXPECT_LT((got - expected).abs().max().item<double>(), 1e-4);
  // Each block's attention is in the graph once, for any batch, not once per image and head
  // (72 softmax nodes a block): the trace takes the plain operators.
  int softmaxes = 0;
  for (const auto* node : traced.get_method("forward").graph()->nodes())
    softmaxes += node->kind() == c10::Symbol::fromQualString("aten::softmax") ||
                 node->kind() == c10::Symbol::fromQualString("aten::_softmax");
  EXPECT_GE(softmaxes, 12);
  EXPECT_LT(softmaxes, 72);
  at::set_num_threads(threads_before);
}

}  // namespace
}  // namespace smartway::model
