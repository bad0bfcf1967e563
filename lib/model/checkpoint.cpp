#include "model/checkpoint.h"

#include <torch/torch.h>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/errors.h"
#include "core/hash.h"
#include "model/weights.h"

namespace smartway::model {
namespace fs = std::filesystem;

WaypointModelConfig modelConfigOf(const Checkpoint& c) {
  const auto cfg = core::Config::fromString(c.model_yaml, "checkpoint model_config");
  auto m = WaypointModelConfig::fromConfig(cfg.root());
  cfg.checkAllKeysUsed();
  return m;
}

std::unique_ptr<WaypointModel> buildSeededModel(const WaypointModelConfig& config, uint64_t seed) {
  torch::manual_seed(seed);
  return std::make_unique<WaypointModel>(config);
}

std::unique_ptr<WaypointModel> modelFromCheckpoint(const Checkpoint& c) {
  auto model = buildSeededModel(modelConfigOf(c), static_cast<uint64_t>(c.seed));
  if (encoderWeightsHash(*model) != c.encoder_hash)
    throw core::InputError("the encoder weights differ from those the checkpoint was trained on");
  loadStateDict(*model->predictor(), c.predictor);
  return model;
}

RigAdaptation adaptRig(const WaypointModel& model, const Checkpoint& c, const core::CameraRigConfig& rig,
                       bool allow_rig_change) {
  RigAdaptation a;
  a.training_rig = c.camera_rig;
  if (!c.camera_rig.empty()) {
    const auto trained = core::CameraRigConfig::fromJson(c.camera_rig);
    a.rig_changed = trained != rig;
    if (a.rig_changed && !allow_rig_change)
      throw core::InputError("the images come from another camera rig than the checkpoint was trained on (trained: " +
                             trained.describe() + "; now: " + rig.describe() +
                             "); set eval.allow_rig_change: true to evaluate across rigs");
  }
  try {
    model.checkImageSizes(rig.num_views, rig.rgb.width, rig.rgb.height, rig.depth.width, rig.depth.height);
  } catch (const core::InputError&) {
    if (!allow_rig_change) throw;
    a.resize = true;  // to the encoders' training input
    const auto in = model.inputSize();
    model.checkImageSizes(rig.num_views, in.rgb_width, in.rgb_height, in.depth_width, in.depth_height);
  }
  return a;
}

std::string RigAdaptation::toJson(const core::CameraRigConfig& evaluation_rig) const {
  return "{\"training\": " + (training_rig.empty() ? std::string("null") : training_rig) +
         ", \"evaluation\": " + evaluation_rig.toJson() + ", \"changed\": " + (rig_changed ? "true" : "false") +
         ", \"resized\": " + (resize ? "true" : "false") + "}";
}

std::string encoderWeightsHash(const WaypointModel& model) {
  core::Fnv1a64 h;
  auto mix = [&](const torch::nn::Module& m) {
    for (const auto& [name, t] : stateDict(m)) {
      const auto c = t.to(torch::kFloat).contiguous();
      h.add(name).add(c.data_ptr(), static_cast<size_t>(c.numel()) * sizeof(float));
    }
  };
  if (model.rgbEncoder()) mix(*model.rgbEncoder());
  mix(*model.depthEncoder());
  return h.hex();
}

}  // namespace smartway::model
