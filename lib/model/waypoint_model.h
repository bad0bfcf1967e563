#pragma once
// WaypointModel: encoders + predictor + NMS, configured from one YAML block:
//
//   model:
//     rgb_encoder: resnet50 | dinov2_vits14 | dinov2_vits14_reg | none   (none: depth_only)
//     fusion: cwp | cross_attention | depth_only
//     weights: {rgb: FILE, depth: FILE, predictor: FILE}   ({name: tensor} files)
//     random_init: false        # true: a missing weights file means random weights
//     precision: fp32 | bf16    # the frozen RGB encoder's dtype
//     depth_bf16: false         # the depth encoder in bf16 too (GroupNorm in bf16 is ~2x slower
//                               # than fp32 on this CPU, so it stays fp32 by default)
//     predictor_bf16: false     # also run the predictor head in bfloat16
//     dropout: true             # false: no dropout in the head
//     nms: {max_waypoints: 5, row_window: 5, column_window: 7, min_score: 0, cwp_compat: false}
//
// The frozen encoders run in eval mode under NoGradGuard; images go in as uint8 RGB
// [B, V, H, W, 3] and depth [B, V, H, W] in [0, 1].
#include <memory>
#include <string>

#include "model/encoders.h"
#include "model/nms.h"
#include "model/predictor.h"

namespace smartway::core {
class ConfigSection;
}

namespace smartway::model {

struct WaypointModelConfig {
  std::string rgb_encoder = "resnet50";
  std::string fusion = "cwp";
  std::string rgb_weights, depth_weights, predictor_weights;
  bool random_init = false;
  bool bf16_encoders = false;  ///< RGB encoder in bfloat16
  bool bf16_depth = false;     ///< depth encoder in bfloat16
  bool bf16_predictor = false;
  bool dropout = true;  ///< false sets every dropout of the head to 0 (exact data-parallel parity)
  NmsOptions nms;

  static WaypointModelConfig fromConfig(const core::ConfigSection& section);
  /// The predictor options these encoders imply (feature sizes, fusion).
  PredictorOptions predictorOptions() const;
};

struct ViewFeatures {
  torch::Tensor rgb;    ///< [B*V, 2048, 7, 7] or [B*V, 384]; undefined for depth_only
  torch::Tensor depth;  ///< [B*V, 128, 4, 4]
};

/// Float logits [B, 120, 12] of float features, whatever the head's dtype: the features are cast
/// to the head's parameter dtype (bf16 for predictor_bf16) and the logits back to float.
torch::Tensor predictLogits(WaypointPredictor& predictor, const ViewFeatures& features);

class WaypointModel {
 public:
  /// Builds the model and loads its weights (InputError for missing or mismatched files).
  explicit WaypointModel(const WaypointModelConfig& config);

  /// Frozen encoders, no gradients: rgb uint8 [B, V, H, W, 3], depth float [B, V, H, W].
  ViewFeatures encode(const torch::Tensor& rgb_u8, const torch::Tensor& depth) const;
  /// Predictor head: logits [B, 120, 12] (fp32).
  torch::Tensor predict(const ViewFeatures& features) const;
  /// Waypoints of one panorama's logits [120, 12].
  std::vector<Waypoint> waypoints(const torch::Tensor& logits) const;

  const WaypointModelConfig& config() const { return config_; }
  WaypointPredictor& predictor() { return predictor_; }
  /// The encoders as modules (for export and benchmarks); null when absent.
  std::shared_ptr<torch::nn::Module> rgbEncoder() const { return rgb_; }
  DdppoDepthEncoder depthEncoder() const { return depth_; }

 private:
  WaypointModelConfig config_;
  std::shared_ptr<torch::nn::Module> rgb_;
  // Frozen: forward never changes them, but LibTorch's forward is not const.
  mutable ResNet50 resnet_{nullptr};
  mutable DinoV2 dino_{nullptr};
  mutable DdppoDepthEncoder depth_{nullptr};
  mutable WaypointPredictor predictor_{nullptr};
};

}  // namespace smartway::model
