#include "model/encoders.h"

#include <ATen/Parallel.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>

#include "model/weights.h"
#include "core/errors.h"
#include "parity.h"

namespace smartway::model {
namespace {

TEST(Encoders, ResNet50MatchesTorchvision) {
  const auto dir = parity::files("resnet50");
  const auto io = parity::io("resnet50");
  ResNet50 net(ResNet50Options().with_fc(true));
  const auto report = loadStateDict(*net, dir / "resnet50_weights.pt");
  EXPECT_EQ(report.loaded, 320);  // 161 parameters + 159 BN buffers, torchvision's state dict
  net->eval();
  torch::NoGradGuard no_grad;
  EXPECT_LT(parity::maxAbsDiff(net->forward(io.at("input")), io.at("logits")), 1e-4);
  // The trunk (last two children removed) as the predictor uses it: fc keys are ignored.
  ResNet50 trunk;
  loadStateDict(*trunk, dir / "resnet50_weights.pt", {"", {"fc."}});
  trunk->eval();
  const auto out = trunk->forward(io.at("input"));
  EXPECT_EQ(out.sizes(), (std::vector<int64_t>{2, 2048, 7, 7}));
  EXPECT_LT(parity::maxAbsDiff(out, io.at("output")), 1e-4);
}

TEST(Encoders, ResNet50RejectsFcKeysUnlessIgnored) {
  ResNet50 trunk;
  try {
    loadStateDict(*trunk, parity::files("resnet50") / "resnet50_weights.pt");
    FAIL() << "expected unexpected keys";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fc.weight"), std::string::npos) << e.what();
  }
}

void checkDino(const std::string& variant, DinoV2Options options) {
  const auto io = parity::io(variant);
  DinoV2 vit(options);
  parity::loadWeights(vit, variant);
  torch::NoGradGuard no_grad;
  const auto cls = vit->forward(io.at("input"));
  EXPECT_EQ(cls.sizes(), (std::vector<int64_t>{2, 384}));
  EXPECT_LT(parity::maxAbsDiff(cls, io.at("output")), 1e-4) << variant;
}

TEST(Encoders, DinoV2Vits14MatchesHubStructure) {
  checkDino("dinov2_vits14", DinoV2Options::vits14());
}
TEST(Encoders, DinoV2Vits14RegMatchesHubStructure) {
  checkDino("dinov2_vits14_reg", DinoV2Options::vits14_reg());
}

// fp32 inference attention (one image and head per task, encoders.cpp) against the plain ops
// autograd takes, at one and two threads.
TEST(Encoders, DinoBlockInferenceAttentionMatchesThePlainOps) {
  torch::manual_seed(0);
  DinoBlock block(384, 6, 4);
  const auto x = torch::randn({3, 261, 384});
  const auto plain = block->forward(x.clone().requires_grad_());
  ASSERT_TRUE(plain.grad_fn() != nullptr);
  const int threads_before = at::get_num_threads();
  for (const int threads : {1, 2}) {
    at::set_num_threads(threads);
    torch::NoGradGuard no_grad;
    EXPECT_LT(parity::maxAbsDiff(block->forward(x), plain.detach()), 1e-5) << threads;
  }
  at::set_num_threads(threads_before);
}

// forwardRows: the first rows of forward, every token still a key (what DINOv2's CLS-only last
// block relies on), on both attention paths.
TEST(Encoders, DinoBlockForwardRowsIsTheFirstRowsOfForward) {
  torch::manual_seed(1);
  DinoBlock block(384, 6, 4);
  torch::NoGradGuard no_grad;
  const auto x = torch::randn({2, 261, 384});
  const auto all = block->forward(x);
  for (const int64_t rows : {1, 5, 261})
    EXPECT_LT(parity::maxAbsDiff(block->forwardRows(x, rows), all.narrow(1, 0, rows)), 1e-5)
        << rows;
  EXPECT_THROW(block->forwardRows(x, 0), c10::Error);
  EXPECT_THROW(block->forwardRows(x, 262), c10::Error);
}

// forward computes the CLS token alone through the last block; tokens() computes them all.
TEST(Encoders, DinoV2ForwardIsTheClsOfAllTokens) {
  DinoV2 vit(DinoV2Options::vits14_reg());
  parity::loadWeights(vit, "dinov2_vits14_reg");
  torch::NoGradGuard no_grad;
  const auto x = parity::io("dinov2_vits14_reg").at("input");
  EXPECT_LT(parity::maxAbsDiff(vit->forward(x), vit->tokens(x).select(1, 0)), 1e-5);
}

TEST(Encoders, DinoV2InterpolationsDiffer) {
  DinoV2 a(DinoV2Options::vits14()), b(DinoV2Options::vits14_reg());
  torch::NoGradGuard no_grad;
  const auto pos = torch::randn({1, 1 + 37 * 37, 384});
  for (auto* m : {&a, &b}) (*m)->named_parameters()["pos_embed"].copy_(pos);
  const auto pa = a->interpolatePosEmbed(16, 16), pb = b->interpolatePosEmbed(16, 16);
  EXPECT_EQ(pa.sizes(), pb.sizes());
  EXPECT_GT(parity::maxAbsDiff(pa, pb), 1e-3);  // scale-factor sampling vs antialiased resize
}

// bf16 in, bf16 out, statistics in fp32: within bf16's rounding (2^-8 relative) of the fp32
// LayerNorm of the same bf16 values and parameters (this LibTorch's own bf16 LayerNorm misses
// that by up to 0.25 on this input); fp32 input is the module's own forward.
TEST(Encoders, LayerNormInFloatRoundsOnlyItsOutput) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(0);
  torch::nn::LayerNorm norm(torch::nn::LayerNormOptions({384}).eps(1e-6));
  norm->weight.normal_(1.0, 0.2);
  norm->bias.normal_(0.0, 0.2);
  const auto x = 40.0 + 3.0 * torch::randn({2, 7, 384});  // an offset bf16 statistics would feel
  EXPECT_TRUE(torch::equal(layerNormInFloat(norm, x), norm->forward(x)));

  norm->to(torch::kBFloat16);
  const auto low = x.to(torch::kBFloat16);
  const auto out = layerNormInFloat(norm, low);
  EXPECT_EQ(out.scalar_type(), torch::kBFloat16);
  const auto exact = torch::layer_norm(low.to(torch::kFloat), {384}, norm->weight.to(torch::kFloat),
                                       norm->bias.to(torch::kFloat), 1e-6);
  const auto error = (out.to(torch::kFloat) - exact).abs();
  EXPECT_TRUE((error <= exact.abs() * std::ldexp(1.0, -8) + 1e-30).all().item<bool>())
      << "max error " << error.max().item<double>();
}

TEST(Encoders, DdppoFromHabitatCheckpointThroughExportScript) {
  const auto dir = parity::files("ddppo");
  const auto r = smartway::testing::runCommand(
      smartway::testing::python() + " scripts/export_weights.py " +
      (dir / "ddppo_checkpoint.pth").string() + " " + (dir / "ddppo_export.pt").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  DdppoDepthEncoder enc;
  loadStateDict(*enc, dir / "ddppo_export.pt", {"actor_critic.net.visual_encoder.", {}});
  enc->eval();
  torch::NoGradGuard no_grad;
  const auto io = parity::io("ddppo");
  const auto out = enc->forward(io.at("input"));
  EXPECT_EQ(out.sizes(), (std::vector<int64_t>{2, 128, 4, 4}));
  EXPECT_LT(parity::maxAbsDiff(out, io.at("output")), 1e-4);
}

// bf16 encoders on the parity weights and inputs: the relative deviation from fp32
// (max |bf16 - fp32| / max |fp32|) and the cosine similarity of the flattened outputs.
// The deviation depends on the CPU: oneDNN's bf16 kernels round differently with and without
// AVX-512 (measured on an AVX2-only AMD EPYC: resnet50 0.091, dinov2 0.039, ddppo 0.269;
// earlier hosts gave less), so the bounds hold for both and the cosine carries the check.
struct Bf16Deviation {
  double relative = 0, cosine = 0;
};
Bf16Deviation bf16Deviation(torch::nn::Module& m,
                            const std::function<torch::Tensor(const torch::Tensor&)>& fwd,
                            const torch::Tensor& batch) {
  torch::NoGradGuard no_grad;
  m.eval();
  // One sample: bf16 is emulated (30-70x slower than fp32) on hosts without AVX512_BF16.
  const auto x = batch.slice(0, 0, 1);
  const auto ref = fwd(x);
  m.to(torch::kBFloat16);
  const auto low = fwd(x.to(torch::kBFloat16)).to(torch::kFloat);
  m.to(torch::kFloat);
  return {(low - ref).abs().max().item<double>() / ref.abs().max().item<double>(),
          torch::cosine_similarity(low.flatten(), ref.flatten(), 0).item<double>()};
}

TEST(Encoders, Bf16DeviationIsSmall) {
  ResNet50 net;
  loadStateDict(*net, parity::files("resnet50") / "resnet50_weights.pt", {"", {"fc."}});
  const auto resnet = bf16Deviation(
      *net, [&](const torch::Tensor& x) { return net->forward(x); },
      parity::io("resnet50").at("input"));
  DinoV2 vit(DinoV2Options::vits14_reg());
  parity::loadWeights(vit, "dinov2_vits14_reg");
  const auto dino = bf16Deviation(
      *vit, [&](const torch::Tensor& x) { return vit->forward(x); },
      parity::io("dinov2_vits14_reg").at("input"));
  DdppoDepthEncoder enc;
  const auto dir = parity::files("ddppo");
  smartway::testing::runCommand(smartway::testing::python() + " scripts/export_weights.py " +
                                (dir / "ddppo_checkpoint.pth").string() + " " +
                                (dir / "ddppo_bf16.pt").string());
  loadStateDict(*enc, dir / "ddppo_bf16.pt", {"actor_critic.net.visual_encoder.", {}});
  const auto ddppo = bf16Deviation(
      *enc, [&](const torch::Tensor& x) { return enc->forward(x); },
      parity::io("ddppo").at("input"));
  std::cout << "bf16 relative deviation / cosine: resnet50 " << resnet.relative << " / "
            << resnet.cosine << ", dinov2_vits14_reg " << dino.relative << " / " << dino.cosine
            << ", ddppo " << ddppo.relative << " / " << ddppo.cosine << std::endl;
  EXPECT_LT(resnet.relative, 0.15);
  EXPECT_LT(dino.relative, 0.08);
  EXPECT_GT(resnet.cosine, 0.99);
  EXPECT_GT(dino.cosine, 0.99);
  // GroupNorm statistics in bf16 drift: the depth encoder stays fp32 unless depth_bf16 is set.
  EXPECT_LT(ddppo.relative, 0.4);
  EXPECT_GT(ddppo.cosine, 0.95);
}

TEST(Encoders, ZeroInitResidualBranchesZeroesTheLastNormOfEveryBlock) {
  auto count_zeroed = [](torch::nn::Module& m, const std::string& suffix) {
    int blocks = 0, zero = 0;
    for (const auto& p : m.named_parameters()) {
      const auto& n = p.key();
      if (n.size() < suffix.size() ||
          n.compare(n.size() - suffix.size(), suffix.size(), suffix) != 0)
        continue;
      ++blocks;
      zero += p.value().abs().max().item<double>() == 0.0;
    }
    return std::make_pair(blocks, zero);
  };
  DdppoDepthEncoder depth;
  EXPECT_EQ(count_zeroed(*depth, ".convs.7.weight"), std::make_pair(16, 0));
  zeroInitResidualBranches(*depth);
  EXPECT_EQ(count_zeroed(*depth, ".convs.7.weight"),
            std::make_pair(16, 16));  // 3 + 4 + 6 + 3 bottlenecks
  ResNet50 rgb;
  zeroInitResidualBranches(*rgb);
  EXPECT_EQ(count_zeroed(*rgb, ".bn3.weight"), std::make_pair(16, 16));
  // Identity blocks: the trunk still maps different depth images to different features.
  const auto a = depth->forward(torch::rand({1, 1, 256, 256})),
             b = depth->forward(torch::rand({1, 1, 256, 256}));
  EXPECT_GT((a - b).abs().max().item<double>(), 1e-3);
  torch::nn::Linear not_a_resnet(2, 2);
  EXPECT_THROW(zeroInitResidualBranches(*not_a_resnet), c10::Error);
}

TEST(Encoders, WrongInputShapesAreClearErrors) {
  ResNet50 net;
  EXPECT_THROW(net->forward(torch::zeros({1, 1, 64, 64})), c10::Error);
  DinoV2 vit;
  EXPECT_THROW(vit->forward(torch::zeros({1, 3, 100, 100})), c10::Error);  // not a multiple of 14
  DdppoDepthEncoder enc;
  EXPECT_THROW(enc->forward(torch::zeros({1, 3, 256, 256})), c10::Error);
}

}  // namespace
}  // namespace smartway::model
