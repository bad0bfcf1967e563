#pragma once
// Layer model: encoders, fusion, transformer, NMS, weight import, checkpoints (LibTorch). Never
// touches the simulator, datasets or any file other than weights and checkpoints.
//
// WaypointModel: encoders + predictor + NMS, configured from one YAML block:
//
//   model:
//     rgb_encoder: resnet50 | dinov2_vits14 | dinov2_vits14_reg | none   (none: depth_only)
//     fusion: cwp | cross_attention | depth_only
//     weights: {rgb: FILE, depth: FILE, predictor: FILE}   ({name: tensor} files; an unset
//                               # predictor is a fresh head, what train_waypoint starts from)
//     random_init: false        # true: a missing encoder file means random weights
//     precision: {rgb: fp32, depth: fp32, head: fp32}      # each fp32 | bf16, see Precision
//     dropout: true             # false: no dropout in the head
//     nms: {max_waypoints: 5, row_window: 5, column_window: 7, min_score: 0, cwp_compat: false}
//     input_adapter: resize     # resize | exact: how views of any camera reach the encoders
//
// The frozen encoders run in eval mode under NoGradGuard; images go in as uint8 RGB
// [B, V, H, W, 3] and depth [B, V, H, W] in [0, 1], of any camera: `input_adapter` (InputAdapter)
// is the one rule that brings them to the sizes the encoders were built for, inside encode(), so
// data building, training, evaluation, the TorchScript export and navigate_step all feed a rig
// the same way, and the rule travels in the checkpoint's model config.
//
// Thread safety: encode / predict / waypoints are const and may run from several threads at
// once (LibTorch modules in eval mode under NoGradGuard keep no per-call state); training the
// predictor (predictor()) must not overlap with them.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/camera_rig.h"
#include "core/enum_names.h"
#include "core/image.h"
#include "model/encoders.h"
#include "model/nms.h"
#include "model/precision.h"
#include "model/predictor.h"

namespace smartway::core {
class ConfigSection;
}

namespace smartway::model {

/// The frozen RGB encoder.
enum class RgbEncoder {
  kResNet50,         ///< "resnet50": torchvision ResNet-50 trunk, 2048 x 7 x 7 per view
  kDinoV2Vits14,     ///< "dinov2_vits14": 384-d CLS token
  kDinoV2Vits14Reg,  ///< "dinov2_vits14_reg": with 4 register tokens (SmartWay's)
  kNone,             ///< "none": no RGB (depth_only fusion)
};
inline constexpr core::EnumName<RgbEncoder> kRgbEncoderNames[] = {
    {RgbEncoder::kResNet50, "resnet50"},
    {RgbEncoder::kDinoV2Vits14, "dinov2_vits14"},
    {RgbEncoder::kDinoV2Vits14Reg, "dinov2_vits14_reg"},
    {RgbEncoder::kNone, "none"},
};
inline const char* rgbEncoderName(RgbEncoder encoder) {
  return core::enumName(kRgbEncoderNames, encoder);
}

/// How RGB views reach the RGB encoder (`rgb_preprocess`).
enum class RgbPreprocess {
  kDirect,    ///< the rendered view as is, ImageNet-normalised
  kHfDinov2,  ///< Hugging Face's facebook/dinov2-small processor, as SmartWay-Code feeds DINOv2
              ///< (base_il_trainer.py:356, DINO_processor): Pillow bicubic resize of the short
              ///< edge to 256, centre crop 224, then ImageNet normalisation
};
inline constexpr core::EnumName<RgbPreprocess> kRgbPreprocessNames[] = {
    {RgbPreprocess::kDirect, "direct"},
    {RgbPreprocess::kHfDinov2, "hf_dinov2"},
};

/// How views reach the encoders (`input_adapter`), applied inside WaypointModel::encode.
///   kResize  a view whose size is not the encoders' (EncoderInputSize) is resized there:
///            depth nearest (no depth invented across edges), RGB bilinear (rgb_preprocess
///            direct; hf_dinov2 has its own resize and crop). This is how SmartWay ran its
///            MP3D-trained predictor on the TurtleBot's OAK-D images (paper Sec. IV-D) and how a
///            predictor trained on the robot's own 256 x 160 depth is fed. A checkpoint used with
///            another camera rig than its training data's is adapted (model::adaptRig logs it).
///   kExact   views must have the encoders' sizes and the training rig; anything else is an
///            InputError naming both rigs.
enum class InputAdapter { kResize, kExact };
inline constexpr core::EnumName<InputAdapter> kInputAdapterNames[] = {
    {InputAdapter::kResize, "resize"},
    {InputAdapter::kExact, "exact"},
};
inline const char* inputAdapterName(InputAdapter adapter) {
  return core::enumName(kInputAdapterNames, adapter);
}

struct WaypointModelConfig {
  RgbEncoder rgb_encoder = RgbEncoder::kResNet50;
  RgbPreprocess rgb_preprocess = RgbPreprocess::kDirect;
  Fusion fusion = Fusion::kCwp;
  std::string rgb_weights, depth_weights, predictor_weights;
  bool random_init = false;
  PrecisionConfig precision;
  bool dropout = true;  ///< false sets every dropout of the head to 0 (exact data-parallel parity)
  NmsOptions nms;
  InputAdapter input_adapter = InputAdapter::kResize;

  /// Reads the block above. The keys of older versions (`precision: bf16`, `depth_bf16`,
  /// `predictor_bf16`) are ConfigErrors naming the `precision: {rgb, depth, head}` keys.
  static WaypointModelConfig fromConfig(const core::ConfigSection& section);
  /// InputError unless the precision fits the encoders (int8 needs a DINOv2 rgb_encoder).
  void checkPrecision() const;
  /// The predictor options these encoders imply (feature sizes, fusion).
  PredictorOptions predictorOptions() const;
  /// "dinov2_vits14_reg / cross_attention", for tables and logs.
  std::string describe() const;
};

struct ViewFeatures {
  torch::Tensor rgb;    ///< [B*V, 2048, 7, 7] or [B*V, 384]; undefined for depth_only
  torch::Tensor depth;  ///< [B*V, 128, 4, 4]
};

/// Float logits [B, 120, 12] of float features: `head` precision as defined above (bf16 runs
/// under CPU autocast; the predictor's parameters stay as they are).
torch::Tensor predictLogits(WaypointPredictor& predictor, const ViewFeatures& features,
                            Precision head);

/// uint8 RGB [N, H, W, 3] through the Hugging Face DINOv2 processor's resize and crop: uint8
/// [N, 224, 224, 3] (normalisation follows in the encoder's preprocess).
torch::Tensor hfDinov2Resize(const torch::Tensor& rgb_u8);

/// A panorama as the encoders take it: rgb uint8 [1, V, H, W, 3], depth float [1, V, H, W].
struct PanoramaTensors {
  torch::Tensor rgb, depth;
};

/// Sizes the encoders need: RGB and depth views, pixels.
struct EncoderInputSize {
  int rgb_width = 224, rgb_height = 224;
  int depth_width = 256, depth_height = 256;
};

/// Stacks one panorama's views (as rendered, or read from a dataset) into tensors, sizes as they
/// are (the model's input_adapter takes it from there).
/// InputError for a view count or view size that differs between views.
PanoramaTensors panoramaTensors(const std::vector<core::ImageU8>& rgb,
                                const std::vector<core::ImageF32>& depth);

/// The kResize rule on tensors: rgb uint8 [N, H, W, 3] (undefined: skipped) and depth float
/// [N, H, W] resized to `size` where they differ from it (bilinear RGB rounded to uint8, nearest
/// depth). `resize_rgb` false leaves RGB as it is (hf_dinov2 resizes it itself).
PanoramaTensors resizeToEncoderInput(const torch::Tensor& rgb_u8, const torch::Tensor& depth,
                                     const EncoderInputSize& size, bool resize_rgb);

class WaypointModel {
 public:
  /// Builds the model and loads its weights (InputError for missing or mismatched files).
  explicit WaypointModel(const WaypointModelConfig& config);

  /// Frozen encoders, no gradients: rgb uint8 [B, V, H, W, 3], depth float [B, V, H, W], any
  /// size (input_adapter brings them to the encoders' sizes or refuses them in checkInput).
  ViewFeatures encode(const torch::Tensor& rgb_u8, const torch::Tensor& depth) const;
  /// Predictor head: logits [B, 120, 12] (fp32).
  torch::Tensor predict(const ViewFeatures& features) const;
  /// Waypoints of one panorama's logits [120, 12].
  std::vector<Waypoint> waypoints(const torch::Tensor& logits) const;

  /// InputError, naming the sizes, unless `views` views of these sizes give the features the
  /// predictor expects (runs the encoders once on zeros; cheap next to any real work).
  void checkImageSizes(int views, int rgb_width, int rgb_height, int depth_width,
                       int depth_height) const;
  /// The sizes the encoders were trained for (224 RGB, 256 depth, square).
  EncoderInputSize inputSize() const { return {}; }
  /// Whether input_adapter resizes views of this rig's sizes before the encoders.
  bool resizesInput(const core::CameraRigConfig& rig) const;
  /// checkImageSizes after input_adapter: InputError, naming the sizes, unless this rig's views
  /// reach the encoders (resized or as they are) and give the features the predictor expects.
  void checkInput(const core::CameraRigConfig& rig) const;

  const WaypointModelConfig& config() const { return config_; }
  /// FNV-1a over the encoders' weights as loaded, before any precision cast, so one checkpoint
  /// is the same model at fp32, bf16 and int8 (what encoderWeightsHash returns).
  const std::string& encoderHash() const { return encoder_hash_; }
  WaypointPredictor& predictor() { return predictor_; }
  /// The encoders as modules (for export and benchmarks); null when absent.
  std::shared_ptr<torch::nn::Module> rgbEncoder() const { return rgb_; }
  DdppoDepthEncoder depthEncoder() const { return depth_; }

 private:
  WaypointModelConfig config_;
  std::string encoder_hash_;
  std::shared_ptr<torch::nn::Module> rgb_;
  // Frozen: forward never changes them, but LibTorch's forward is not const.
  mutable ResNet50 resnet_{nullptr};
  mutable DinoV2 dino_{nullptr};
  mutable DdppoDepthEncoder depth_{nullptr};
  mutable WaypointPredictor predictor_{nullptr};
};

}  // namespace smartway::model
