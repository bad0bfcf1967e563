#include "model/int8_linear.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "model/encoders.h"
#include "model/weights.h"
#include "parity.h"

namespace smartway::model {
namespace {

// The same weights and input as torch.ao.quantization.quantize_dynamic (per-channel, oneDNN) in
// Python: the same int8 result, not merely one near the float layer.
TEST(Int8Linear, MatchesPythonDynamicQuantization) {
  torch::nn::Linear fp(384, 1536);
  loadStateDict(*fp, parity::files("int8_linear") / "int8_linear_weights.pt", {"0.", {}});
  const auto io = parity::io("int8_linear");
  const Int8Linear q(fp);
  const auto out = q(io.at("input"));
  ASSERT_EQ(out.sizes(), io.at("output").sizes());
  EXPECT_LT((out - io.at("output")).abs().max().item<double>(), 1e-4);
  // And near the float layer, as quantization allows.
  const auto diff =
      (out - io.at("float")).norm().item<double>() / io.at("float").norm().item<double>();
  EXPECT_LT(diff, 0.03);  // 7-bit activations (reduce_range) on Gaussian data: ~2 %
  EXPECT_STREQ(Int8Linear::engine(), "onednn");
}

// DINOv2 with int8 blocks gives nearly the fp32 CLS token (what the waypoint head sees).
TEST(Int8Linear, DinoV2CLSTokenStaysClose) {
  DinoV2 vit(DinoV2Options::vits14_reg());
  parity::loadWeights(vit, "dinov2_vits14_reg");
  torch::NoGradGuard no_grad;
  const auto x = parity::io("dinov2_vits14_reg").at("input");
  const auto ref = vit->forward(x);
  vit->quantizeInt8();
  const auto low = vit->forward(x);
  const double cosine = torch::cosine_similarity(low.flatten(), ref.flatten(), 0).item<double>();
  const double relative = (low - ref).norm().item<double>() / ref.norm().item<double>();
  // All tokens through the last block: its int8 layers take every token's range, not the CLS's.
  const auto all = vit->tokens(x).select(1, 0);
  const double relative_all = (all - ref).norm().item<double>() / ref.norm().item<double>();
  std::cout << "int8 DINOv2 CLS: relative deviation " << relative << " (all tokens " << relative_all
            << "), cosine " << cosine << std::endl;
  EXPECT_GT(cosine, 0.99);
  EXPECT_LT(relative, 0.15);
  EXPECT_GT(relative, 0.0);                                 // the int8 path ran
  EXPECT_NEAR(relative, relative_all, 0.1 * relative_all);  // the CLS-only range costs nothing
}

}  // namespace
}  // namespace smartway::model
