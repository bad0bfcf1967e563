#pragma once
// Layer model: encoders, fusion, transformer, NMS, weight import, checkpoints (LibTorch). Never
// touches the simulator, datasets or any file other than weights and checkpoints.
//
// Frozen visual encoders of the waypoint predictor (docs/reference.md section 5), as PyTorch C++
// frontend modules whose parameter and buffer names match the Python state dicts they load:
//
//   ResNet50          torchvision layout (conv1, bn1, layer1..4, fc); forward gives the
//                     2048 x 7 x 7 map of a 224 x 224 view (the last two children removed).
//   DinoV2            ViT-S/14 as torch.hub builds it (patch_embed, cls_token, pos_embed,
//                     register_tokens, blocks.N.{norm1, attn.qkv, attn.proj, ls1, norm2, mlp, ls2},
//                     norm); forward gives the 384-d CLS token per view.
//   DdppoDepthEncoder habitat-baselines' GroupNorm ResNet-50 (32 base planes, 16 groups) with
//                     2x average pooling in front and compression to 128 x 4 x 4, under the
//                     names of `actor_critic.net.visual_encoder.*` (prefix stripped).
#include <torch/nn/module.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/modules/container/sequential.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/modules/normalization.h>
#include <torch/nn/pimpl.h>

#include <optional>

#include "model/int8_linear.h"

namespace smartway::model {

// ---- torchvision ResNet-50 ----------------------------------------------------------------------

class BottleneckImpl : public torch::nn::Module {
 public:
  BottleneckImpl(int64_t inplanes, int64_t planes, int64_t stride, bool downsample);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr}, conv3{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr}, bn2{nullptr}, bn3{nullptr};
  torch::nn::Sequential downsample{nullptr};
};
TORCH_MODULE(Bottleneck);

struct ResNet50Options {
  TORCH_ARG(bool, with_fc) = false;  ///< keep the 1000-way classifier (for full torchvision parity)
};

class ResNet50Impl : public torch::nn::Module {
 public:
  explicit ResNet50Impl(ResNet50Options options = {});
  /// x: [N, 3, H, W] ImageNet-normalised -> [N, 2048, H/32, W/32] (or [N, 1000] with_fc).
  torch::Tensor forward(const torch::Tensor& x);
  /// uint8 RGB [N, H, W, 3] -> normalised float [N, 3, H, W] (ImageNet mean / std).
  static torch::Tensor preprocess(const torch::Tensor& rgb_u8);

  ResNet50Options options;

 private:
  torch::nn::Conv2d conv1{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr};
  torch::nn::Sequential layer1{nullptr}, layer2{nullptr}, layer3{nullptr}, layer4{nullptr};
  torch::nn::Linear fc{nullptr};
};
TORCH_MODULE(ResNet50);

// ---- DINOv2 ViT-S/14 -----------------------------------------------------------------------

enum class PosEmbedInterpolation {
  ScaleFactor,  ///< dinov2_vits14: bicubic, scale_factor (n + 0.1) / 37, antialias off
  TargetSize,   ///< dinov2_vits14_reg: bicubic, size (n, n), antialias on
};

struct DinoV2Options {
  TORCH_ARG(int64_t, embed_dim) = 384;
  TORCH_ARG(int64_t, depth) = 12;
  TORCH_ARG(int64_t, heads) = 6;
  TORCH_ARG(int64_t, mlp_ratio) = 4;
  TORCH_ARG(int64_t, patch_size) = 14;
  TORCH_ARG(int64_t, pretrain_grid) = 37;   ///< pos_embed covers 37 x 37 patches (518 px)
  TORCH_ARG(int64_t, register_tokens) = 4;  ///< 0 for dinov2_vits14
  TORCH_ARG(PosEmbedInterpolation, interpolation) = PosEmbedInterpolation::TargetSize;

 public:  // TORCH_ARG leaves the struct in a private section
  static DinoV2Options vits14() {
    return DinoV2Options().register_tokens(0).interpolation(PosEmbedInterpolation::ScaleFactor);
  }
  static DinoV2Options vits14_reg() { return DinoV2Options(); }
};

class DinoBlockImpl : public torch::nn::Module {
 public:
  DinoBlockImpl(int64_t dim, int64_t heads, int64_t mlp_ratio);
  torch::Tensor forward(const torch::Tensor& x);
  /// The block's output for the first `rows` tokens only, every token still a key and a value:
  /// forward(x).narrow(1, 0, rows), without the work for the other rows.
  torch::Tensor forwardRows(const torch::Tensor& x, int64_t rows);
  /// From now on qkv, proj, fc1 and fc2 run as Int8Linear (the weights as they are now).
  void quantizeInt8();

 private:
  int64_t heads_;
  torch::nn::LayerNorm norm1{nullptr}, norm2{nullptr};
  torch::nn::Linear qkv{nullptr}, proj{nullptr}, fc1{nullptr}, fc2{nullptr};
  std::optional<Int8Linear> qkv_int8, proj_int8, fc1_int8, fc2_int8;
  torch::Tensor gamma1, gamma2;
};
TORCH_MODULE(DinoBlock);

class DinoV2Impl : public torch::nn::Module {
 public:
  explicit DinoV2Impl(DinoV2Options options = {});
  /// x: [N, 3, H, W] ImageNet-normalised, H and W multiples of 14 -> CLS token [N, 384].
  torch::Tensor forward(const torch::Tensor& x);
  /// All tokens after the final norm: [N, 1 + registers + patches, 384].
  torch::Tensor tokens(const torch::Tensor& x);
  /// The positional embedding resized for an h x w patch grid, as the hub variant does it.
  torch::Tensor interpolatePosEmbed(int64_t h, int64_t w) const;
  /// Every block's Linear layers as Int8Linear (`precision.rgb: int8`); the patch embedding
  /// (a convolution, ~1 % of the FLOPs) and the norms stay fp32.
  void quantizeInt8();

  DinoV2Options options;

 private:
  /// Patch embedding, CLS and register tokens, position add: the first block's input.
  torch::Tensor embed(const torch::Tensor& x);

  torch::nn::Conv2d patch_proj{nullptr};
  torch::Tensor cls_token, pos_embed, register_tokens, mask_token;
  std::vector<DinoBlock> blocks;
  torch::nn::LayerNorm norm{nullptr};
};
TORCH_MODULE(DinoV2);

/// `norm` over `x` computed in fp32 whatever their dtype, the output in x's dtype (ours, issue
/// 24). DINOv2 normalizes with it: this LibTorch's bf16 LayerNorm ran ~8x slower than its fp32
/// one on a native-bf16 CPU (2-core AMD EPYC with AVX512_BF16: 10.7-13.9 against 1.4 ms over a
/// panorama's 3132 x 384 tokens, the round trip 0.4 ms), and the statistics are exact in fp32;
/// only the output is rounded. fp32 input is `norm->forward(x)` itself.
torch::Tensor layerNormInFloat(torch::nn::LayerNorm& norm, const torch::Tensor& x);

// ---- DD-PPO depth encoder ------------------------------------------------------------------

class GnBottleneckImpl : public torch::nn::Module {
 public:
  GnBottleneckImpl(int64_t inplanes, int64_t planes, int64_t groups, int64_t stride,
                   bool downsample);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Sequential convs{nullptr}, downsample{nullptr};
};
TORCH_MODULE(GnBottleneck);

/// habitat-baselines ResNet: conv1 = Sequential(conv 7x7, GroupNorm, ReLU), maxpool, layer1..4.
class GnResNetImpl : public torch::nn::Module {
 public:
  GnResNetImpl(int64_t base_planes, int64_t groups);
  torch::Tensor forward(const torch::Tensor& x);
  int64_t final_channels = 0;

 private:
  torch::nn::Sequential conv1{nullptr}, layer1{nullptr}, layer2{nullptr}, layer3{nullptr},
      layer4{nullptr};
};
TORCH_MODULE(GnResNet);

struct DdppoDepthEncoderOptions {
  TORCH_ARG(int64_t, base_planes) = 32;
  TORCH_ARG(int64_t, groups) = 16;
  TORCH_ARG(int64_t, input_size) = 256;  ///< depth images are input_size^2 (before the 2x pool)
  TORCH_ARG(int64_t, compression_channels) = 128;
};

class DdppoDepthEncoderImpl : public torch::nn::Module {
 public:
  explicit DdppoDepthEncoderImpl(DdppoDepthEncoderOptions options = {});
  /// depth: [N, 1, 256, 256] in [0, 1] -> [N, 128, 4, 4].
  torch::Tensor forward(const torch::Tensor& depth);

  DdppoDepthEncoderOptions options;

 private:
  GnResNet backbone{nullptr};
  torch::nn::Sequential compression{nullptr};
};
TORCH_MODULE(DdppoDepthEncoder);

/// For a ResNet used frozen without pretrained weights: zeroes the scale of the last norm layer
/// of every residual branch (torchvision's zero_init_residual), so each block starts as the
/// identity and the trunk acts as a shallow random network. A deep random ResNet mixes its input
/// away: on the demo data a linear probe of the obstacle map from random DD-PPO features reaches
/// 83 % with the default init and 89 % with this one (raw pooled depth: 92 %).
/// Works on ResNet50 (bn3) and DdppoDepthEncoder (convs.7); throws for other modules.
void zeroInitResidualBranches(torch::nn::Module& resnet);

}  // namespace smartway::model
