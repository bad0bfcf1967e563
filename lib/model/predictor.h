#pragma once
// Layer model: encoders, fusion, transformer, NMS, weight import, checkpoints (LibTorch). Never
// touches the simulator, datasets or any file other than weights and checkpoints.
//
// The waypoint predictor head (CWP's BinaryDistPredictor_TRM and SmartWay's variant,
// docs/reference.md section 5), with the parameter names of their checkpoints:
//
//   fusion cwp                visual_fc_rgb (Flatten, Linear(100352, 768), ReLU),
//                             visual_fc_depth (Flatten, Linear(2048, 768), ReLU),
//                             visual_merge (Linear(1536, 768), ReLU) on the concatenation
//   fusion cross_attention    SmartWay: pre_fuse = query_linear(384 -> 768) of the DINOv2 CLS
//                             token, key/value_linear of the depth token, multihead_attn
//                             (12 heads; view i sees the depth of views i-1, i, i+1), dropout,
//                             norm1(attn + depth), ffn 768 -> 3072 -> 768, dropout, norm2
//   fusion depth_only         ETPNav: visual_fc_depth alone
// then waypoint_TRM (2 BERT layers, 768 hidden, 12 heads, GELU, LayerNorm eps 1e-12, no
// positional embedding, view r attends to r-1, r, r+1) and vis_classifier (Linear, ReLU,
// Linear(768, 120)) per view, reshaped to 120 x 12 and rolled by 5 rows. No sigmoid.
#include <torch/nn/module.h>
#include <torch/nn/modules/activation.h>
#include <torch/nn/modules/container/sequential.h>
#include <torch/nn/modules/dropout.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/modules/normalization.h>
#include <torch/nn/pimpl.h>

#include <optional>
#include <string>
#include <vector>

#include "core/enum_names.h"

namespace smartway::model {

/// How RGB and depth features meet (docs/reference.md section 5).
enum class Fusion {
  kCwp,             ///< "cwp": concatenation MLP of CWP
  kCrossAttention,  ///< "cross_attention": SmartWay's masked cross-attention
  kDepthOnly,       ///< "depth_only": ETPNav, no RGB
};
inline constexpr core::EnumName<Fusion> kFusionNames[] = {
    {Fusion::kCwp, "cwp"},
    {Fusion::kCrossAttention, "cross_attention"},
    {Fusion::kDepthOnly, "depth_only"},
};
/// The config name of a fusion (kFusionNames).
inline const char* fusionName(Fusion fusion) { return core::enumName(kFusionNames, fusion); }

struct PredictorOptions {
  TORCH_ARG(Fusion, fusion) = Fusion::kCwp;
  TORCH_ARG(int64_t, rgb_feature_dim) = 100352;  ///< 2048*7*7 (ResNet-50) or 384 (DINOv2 CLS)
  TORCH_ARG(int64_t, depth_feature_dim) = 2048;  ///< 128*4*4 (DD-PPO)
  TORCH_ARG(int64_t, hidden) = 768;
  TORCH_ARG(int64_t, layers) = 2;
  TORCH_ARG(int64_t, heads) = 12;
  TORCH_ARG(int64_t, ffn) = 3072;
  TORCH_ARG(double, hidden_dropout) = 0.3;
  TORCH_ARG(double, attention_dropout) = 0.1;
  TORCH_ARG(double, fusion_dropout) = 0.1;
  TORCH_ARG(int64_t, num_views) = 12;
  TORCH_ARG(int64_t, view_neighbours) = 1;  ///< view r attends to views within this many steps
  TORCH_ARG(int64_t, rows) = 120;
  TORCH_ARG(int64_t, columns) = 12;
  TORCH_ARG(int64_t, heatmap_offset) = 5;  ///< the classifier's row roll
};

/// The additive BERT mask: 0 where view r may attend to view c (circular |r - c| <= k),
/// -10000 elsewhere; shape [1, 1, V, V].
torch::Tensor viewAttentionMask(int64_t views, int64_t neighbours);

class BertLayerImpl : public torch::nn::Module {
 public:
  explicit BertLayerImpl(const PredictorOptions& o);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& additive_mask);

 private:
  int64_t heads_;
  torch::nn::Linear query{nullptr}, key{nullptr}, value{nullptr}, attn_dense{nullptr},
      inter_dense{nullptr}, out_dense{nullptr};
  torch::nn::LayerNorm attn_norm{nullptr}, out_norm{nullptr};
  torch::nn::Dropout attn_drop{nullptr}, hidden_drop{nullptr};
};
TORCH_MODULE(BertLayer);

class CrossAttentionFusionImpl : public torch::nn::Module {
 public:
  explicit CrossAttentionFusionImpl(const PredictorOptions& o);
  /// rgb [B, V, rgb_dim], depth [B, V, hidden] -> [B, V, hidden]
  torch::Tensor forward(const torch::Tensor& rgb, const torch::Tensor& depth);

 private:
  int64_t views_, neighbours_;
  torch::nn::Linear query_linear{nullptr}, key_linear{nullptr}, value_linear{nullptr};
  torch::nn::MultiheadAttention multihead_attn{nullptr};
  torch::nn::Dropout dropout1{nullptr}, dropout2{nullptr};
  torch::nn::LayerNorm norm1{nullptr}, norm2{nullptr};
  torch::nn::Sequential ffn{nullptr};
};
TORCH_MODULE(CrossAttentionFusion);

class WaypointPredictorImpl : public torch::nn::Module {
 public:
  explicit WaypointPredictorImpl(PredictorOptions options = {});
  /// rgb_feats [B*V, ...] (ignored by depth_only; may be undefined), depth_feats [B*V, 128, 4, 4]
  /// -> logits [B, 120, 12].
  torch::Tensor forward(const torch::Tensor& rgb_feats, const torch::Tensor& depth_feats);

  PredictorOptions options;

 private:
  torch::nn::Sequential visual_fc_rgb{nullptr}, visual_fc_depth{nullptr}, visual_merge{nullptr},
      vis_classifier{nullptr};
  CrossAttentionFusion pre_fuse{nullptr};
  std::vector<BertLayer> layers_;
  torch::nn::Dropout final_dropout{nullptr};
  torch::Tensor mask_;
};
TORCH_MODULE(WaypointPredictor);

}  // namespace smartway::model
