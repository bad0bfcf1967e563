#include "model/predictor.h"

#include <torch/torch.h>

#include <cmath>
#include <limits>

namespace smartway::model {
namespace nn = torch::nn;
namespace F = torch::nn::functional;

namespace {
// LayerNorm in its parameters' dtype. Under CPU autocast (bf16 training over fp32 weights)
// LibTorch 1.13 leaves layer_norm's input in bf16, which layer_norm rejects; normalising in
// fp32 is also what mixed precision wants. A no-op when input and weights agree.
torch::Tensor layerNorm(nn::LayerNorm& norm, const torch::Tensor& x) {
  return norm(x.to(norm->weight.scalar_type()));
}
}  // namespace

torch::Tensor viewAttentionMask(int64_t views, int64_t k) {
  auto allowed = torch::zeros({views, views});
  for (int64_t r = 0; r < views; ++r)
    for (int64_t d = -k; d <= k; ++d) allowed[r][((r + d) % views + views) % views] = 1.0;
  return ((1.0 - allowed) * -10000.0).view({1, 1, views, views});
}

BertLayerImpl::BertLayerImpl(const PredictorOptions& o) : heads_(o.heads()) {
  const int64_t h = o.hidden();
  // attention.self.{query,key,value}, attention.output.{dense,LayerNorm}, intermediate.dense,
  // output.{dense,LayerNorm}: the pytorch_transformers names of WZ's checkpoints.
  auto attention = register_module("attention", std::make_shared<nn::Module>());
  auto self = attention->register_module("self", std::make_shared<nn::Module>());
  query = self->register_module("query", nn::Linear(h, h));
  key = self->register_module("key", nn::Linear(h, h));
  value = self->register_module("value", nn::Linear(h, h));
  auto attn_out = attention->register_module("output", std::make_shared<nn::Module>());
  attn_dense = attn_out->register_module("dense", nn::Linear(h, h));
  attn_norm =
      attn_out->register_module("LayerNorm", nn::LayerNorm(nn::LayerNormOptions({h}).eps(1e-12)));
  auto intermediate = register_module("intermediate", std::make_shared<nn::Module>());
  inter_dense = intermediate->register_module("dense", nn::Linear(h, o.ffn()));
  auto output = register_module("output", std::make_shared<nn::Module>());
  out_dense = output->register_module("dense", nn::Linear(o.ffn(), h));
  out_norm =
      output->register_module("LayerNorm", nn::LayerNorm(nn::LayerNormOptions({h}).eps(1e-12)));
  attn_drop = register_module("attn_drop", nn::Dropout(o.attention_dropout()));
  hidden_drop = register_module("hidden_drop", nn::Dropout(o.hidden_dropout()));
}

torch::Tensor BertLayerImpl::forward(const torch::Tensor& x, const torch::Tensor& mask) {
  const int64_t b = x.size(0), t = x.size(1), h = x.size(2), d = h / heads_;
  auto split = [&](const torch::Tensor& y) {
    return y.view({b, t, heads_, d}).permute({0, 2, 1, 3});
  };
  auto scores = torch::matmul(split(query(x)), split(key(x)).transpose(-1, -2)) /
                std::sqrt(static_cast<double>(d));
  auto probs = attn_drop(torch::softmax(scores + mask.to(scores.dtype()), -1));
  auto ctx = torch::matmul(probs, split(value(x))).permute({0, 2, 1, 3}).reshape({b, t, h});
  auto attended = layerNorm(attn_norm, hidden_drop(attn_dense(ctx)) + x);
  auto inter = F::gelu(inter_dense(attended));
  return layerNorm(out_norm, hidden_drop(out_dense(inter)) + attended);
}

CrossAttentionFusionImpl::CrossAttentionFusionImpl(const PredictorOptions& o)
    : views_(o.num_views()), neighbours_(o.view_neighbours()) {
  const int64_t h = o.hidden();
  query_linear = register_module("query_linear", nn::Linear(o.rgb_feature_dim(), h));
  key_linear = register_module("key_linear", nn::Linear(h, h));
  value_linear = register_module("value_linear", nn::Linear(h, h));
  multihead_attn = register_module(
      "multihead_attn", nn::MultiheadAttention(nn::MultiheadAttentionOptions(h, o.heads())));
  dropout1 = register_module("dropout1", nn::Dropout(o.fusion_dropout()));
  norm1 = register_module("norm1",
                          nn::LayerNorm(nn::LayerNormOptions({h})));  // eps 1e-5 (nn.LayerNorm)
  ffn = register_module("ffn",
                        nn::Sequential(nn::Linear(h, 4 * h), nn::ReLU(), nn::Linear(4 * h, h)));
  dropout2 = register_module("dropout2", nn::Dropout(o.fusion_dropout()));
  norm2 = register_module("norm2", nn::LayerNorm(nn::LayerNormOptions({h})));
}

torch::Tensor CrossAttentionFusionImpl::forward(const torch::Tensor& rgb,
                                                const torch::Tensor& depth) {
  // Additive mask, -inf = may not attend: Python's boolean mask becomes this, and LibTorch 1.13's
  // C++ multi_head_attention_forward only adds the mask (a bool mask would be added as 0/1).
  auto blocked =
      torch::full({views_, views_}, -std::numeric_limits<float>::infinity(), rgb.options());
  for (int64_t i = 0; i < views_; ++i)
    for (int64_t d = -neighbours_; d <= neighbours_; ++d)
      blocked[i][((i + d) % views_ + views_) % views_] = 0.f;
  auto q = query_linear(rgb).permute({1, 0, 2});  // [V, B, H]: sequence first
  auto k = key_linear(depth).permute({1, 0, 2});
  auto v = value_linear(depth).permute({1, 0, 2});
  auto attn = std::get<0>(multihead_attn->forward(q, k, v, torch::Tensor(), false, blocked))
                  .permute({1, 0, 2});
  auto fused = layerNorm(norm1, dropout1(attn) + depth);
  return layerNorm(norm2, dropout2(ffn->forward(fused)) + fused);
}

WaypointPredictorImpl::WaypointPredictorImpl(PredictorOptions o) : options(o) {
  const Fusion fusion = o.fusion();
  const int64_t h = o.hidden();
  if (fusion == Fusion::kCwp)
    visual_fc_rgb = register_module(
        "visual_fc_rgb",
        nn::Sequential(nn::Flatten(), nn::Linear(o.rgb_feature_dim(), h), nn::ReLU(true)));
  visual_fc_depth = register_module(
      "visual_fc_depth",
      nn::Sequential(nn::Flatten(), nn::Linear(o.depth_feature_dim(), h), nn::ReLU(true)));
  if (fusion == Fusion::kCwp)
    visual_merge =
        register_module("visual_merge", nn::Sequential(nn::Linear(2 * h, h), nn::ReLU(true)));
  if (fusion == Fusion::kCrossAttention)
    pre_fuse = register_module("pre_fuse", CrossAttentionFusion(o));
  auto trm = register_module("waypoint_TRM", std::make_shared<nn::Module>());
  auto bert = trm->register_module("bert", std::make_shared<nn::Module>());
  auto encoder = bert->register_module("encoder", std::make_shared<nn::Module>());
  auto layer = encoder->register_module("layer", std::make_shared<nn::Module>());
  for (int64_t i = 0; i < o.layers(); ++i)
    layers_.push_back(layer->register_module(std::to_string(i), BertLayer(o)));
  final_dropout = register_module("final_dropout", nn::Dropout(o.hidden_dropout()));
  vis_classifier = register_module(
      "vis_classifier", nn::Sequential(nn::Linear(h, h), nn::ReLU(),
                                       nn::Linear(h, o.rows() / o.num_views() * o.columns())));
  mask_ =
      viewAttentionMask(o.num_views(), o.view_neighbours());  // not a buffer: no checkpoint has it
}

torch::Tensor WaypointPredictorImpl::forward(const torch::Tensor& rgb_feats,
                                             const torch::Tensor& depth_feats) {
  const int64_t views = options.num_views();
  TORCH_CHECK(depth_feats.defined() && depth_feats.size(0) % views == 0,
              "depth features must be [B*", views, ", ...], got ", depth_feats.sizes());
  const int64_t b = depth_feats.size(0) / views;
  TORCH_CHECK(depth_feats[0].numel() == options.depth_feature_dim(), "depth features have ",
              depth_feats[0].numel(), " values per view, expected ", options.depth_feature_dim());
  auto depth_x = visual_fc_depth->forward(depth_feats).reshape({b, views, -1});
  torch::Tensor x;
  if (options.fusion() == Fusion::kDepthOnly) {
    x = depth_x;
  } else {
    TORCH_CHECK(rgb_feats.defined() && rgb_feats.size(0) == depth_feats.size(0) &&
                    rgb_feats[0].numel() == options.rgb_feature_dim(),
                "RGB features must be [B*", views, ", ", options.rgb_feature_dim(),
                " values], got ", rgb_feats.defined() ? rgb_feats.sizes() : torch::IntArrayRef{});
    if (options.fusion() == Fusion::kCwp) {
      auto rgb_x = visual_fc_rgb->forward(rgb_feats).reshape({b, views, -1});
      x = visual_merge->forward(torch::cat({rgb_x, depth_x}, -1));
    } else {
      x = pre_fuse(rgb_feats.reshape({b, views, -1}), depth_x);
    }
  }
  const auto mask = mask_.to(x.device());
  for (auto& layer : layers_) x = layer(x, mask);
  auto logits =
      vis_classifier->forward(final_dropout(x)).reshape({b, options.rows(), options.columns()});
  const int64_t off = options.heatmap_offset();
  using torch::indexing::Slice;
  return torch::cat({logits.index({Slice(), Slice(off)}), logits.index({Slice(), Slice(0, off)})},
                    1);
}

}  // namespace smartway::model
