#include "model/waypoint_model.h"

#include <torch/torch.h>

#include <filesystem>

#include "core/config.h"
#include "core/errors.h"
#include "model/weights.h"

namespace smartway::model {

WaypointModelConfig WaypointModelConfig::fromConfig(const core::ConfigSection& s) {
  using core::Bounds;
  WaypointModelConfig c;
  c.rgb_encoder = s.getChoice("rgb_encoder", c.rgb_encoder, {"resnet50", "dinov2_vits14", "dinov2_vits14_reg", "none"});
  c.fusion = s.getChoice("fusion", c.fusion, {"cwp", "cross_attention", "depth_only"});
  const auto w = s.section("weights");
  c.rgb_weights = w.getString("rgb", "");
  c.depth_weights = w.getString("depth", "");
  c.predictor_weights = w.getString("predictor", "");
  c.random_init = s.getBool("random_init", c.random_init);
  c.bf16_encoders = s.getChoice("precision", "fp32", {"fp32", "bf16"}) == "bf16";
  c.bf16_depth = s.getBool("depth_bf16", c.bf16_depth);
  c.bf16_predictor = s.getBool("predictor_bf16", c.bf16_predictor);
  c.dropout = s.getBool("dropout", c.dropout);
  const auto n = s.section("nms");
  c.nms.max_waypoints = n.getInt("max_waypoints", c.nms.max_waypoints, Bounds::between(1, 1440));
  c.nms.row_window = n.getInt("row_window", c.nms.row_window, Bounds::between(0, 60));
  c.nms.column_window = n.getInt("column_window", c.nms.column_window, Bounds::between(0, 12));
  c.nms.min_score = n.getDouble("min_score", c.nms.min_score, Bounds::between(0, 1));
  c.nms.cwp_compat = n.getBool("cwp_compat", c.nms.cwp_compat);
  // Cross-field rules: which encoder each fusion needs.
  if (c.fusion == "depth_only" && c.rgb_encoder != "none") s.fail("rgb_encoder", "depth_only fusion takes rgb_encoder: none");
  if (c.fusion != "depth_only" && c.rgb_encoder == "none") s.fail("rgb_encoder", c.fusion + " fusion needs an RGB encoder");
  if (c.fusion == "cross_attention" && c.rgb_encoder == "resnet50")
    s.fail("fusion", "cross_attention fuses the 384-d DINOv2 CLS token; use a dinov2 rgb_encoder");
  return c;
}

PredictorOptions WaypointModelConfig::predictorOptions() const {
  PredictorOptions o;
  o.fusion(fusion).rgb_feature_dim(rgb_encoder == "resnet50" ? 2048 * 7 * 7 : 384);
  if (!dropout) o.hidden_dropout(0.0).attention_dropout(0.0).fusion_dropout(0.0);
  return o;
}

namespace {
// `frozen_resnet`: random weights start with identity residual blocks (zeroInitResidualBranches).
void loadOrInit(torch::nn::Module& module, const std::string& path, const std::string& what, bool random_init,
                const LoadOptions& options = {}, bool frozen_resnet = false) {
  if (path.empty() || !std::filesystem::exists(path)) {
    if (random_init) {
      if (frozen_resnet) zeroInitResidualBranches(module);
      return;
    }
    throw core::InputError(what + " weights " + (path.empty() ? "are not set" : "not found: " + path) +
                           " (set model.weights." + what + ", or model.random_init: true for random weights)");
  }
  loadStateDict(module, path, options);
}
}  // namespace

WaypointModel::WaypointModel(const WaypointModelConfig& config) : config_(config) {
  if (config.rgb_encoder == "resnet50") {
    resnet_ = ResNet50();
    loadOrInit(*resnet_, config.rgb_weights, "rgb", config.random_init, {"", {"fc."}}, true);
    rgb_ = resnet_.ptr();
  } else if (config.rgb_encoder != "none") {
    dino_ = DinoV2(config.rgb_encoder == "dinov2_vits14" ? DinoV2Options::vits14() : DinoV2Options::vits14_reg());
    loadOrInit(*dino_, config.rgb_weights, "rgb", config.random_init);
    rgb_ = dino_.ptr();
  }
  depth_ = DdppoDepthEncoder();
  // DD-PPO checkpoints keep the encoder under actor_critic.net.visual_encoder.
  loadOrInit(*depth_, config.depth_weights, "depth", config.random_init, {"actor_critic.net.visual_encoder.", {}}, true);
  predictor_ = WaypointPredictor(config.predictorOptions());
  loadOrInit(*predictor_, config.predictor_weights, "predictor", config.random_init, {"", smartwayUnusedKeys()});
  if (rgb_) rgb_->to(config.bf16_encoders ? torch::kBFloat16 : torch::kFloat), rgb_->eval();
  depth_->to(config.bf16_depth ? torch::kBFloat16 : torch::kFloat);
  depth_->eval();
  predictor_->eval();
  if (config.bf16_predictor) predictor_->to(torch::kBFloat16);
}

ViewFeatures WaypointModel::encode(const torch::Tensor& rgb_u8, const torch::Tensor& depth) const {
  torch::NoGradGuard no_grad;
  TORCH_CHECK(depth.dim() == 4, "depth must be [B, V, H, W], got ", depth.sizes());
  const int64_t b = depth.size(0), v = depth.size(1);
  const auto dtype = config_.bf16_encoders ? torch::kBFloat16 : torch::kFloat;
  const auto depth_dtype = config_.bf16_depth ? torch::kBFloat16 : torch::kFloat;
  ViewFeatures f;
  f.depth = depth_->forward(depth.reshape({b * v, 1, depth.size(2), depth.size(3)}).to(depth_dtype)).to(torch::kFloat);
  if (rgb_) {
    TORCH_CHECK(rgb_u8.dim() == 5 && rgb_u8.size(0) == b && rgb_u8.size(1) == v && rgb_u8.size(4) == 3,
                "rgb must be uint8 [B, V, H, W, 3] matching depth, got ", rgb_u8.sizes());
    const auto x = ResNet50Impl::preprocess(rgb_u8.reshape({b * v, rgb_u8.size(2), rgb_u8.size(3), 3})).to(dtype);
    f.rgb = (resnet_ ? resnet_->forward(x) : dino_->forward(x)).to(torch::kFloat);
  }
  return f;
}

torch::Tensor predictLogits(WaypointPredictor& predictor, const ViewFeatures& f) {
  const auto dtype = predictor->parameters().front().scalar_type();
  const auto rgb = f.rgb.defined() ? f.rgb.to(dtype) : f.rgb;
  return predictor->forward(rgb, f.depth.to(dtype)).to(torch::kFloat);
}

torch::Tensor WaypointModel::predict(const ViewFeatures& f) const { return predictLogits(predictor_, f); }

std::vector<Waypoint> WaypointModel::waypoints(const torch::Tensor& logits) const {
  return extractWaypoints(logits, config_.nms);
}

}  // namespace smartway::model
