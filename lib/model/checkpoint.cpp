#include "model/checkpoint.h"

#include <torch/torch.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/errors.h"
#include "core/hash.h"
#include "core/heap.h"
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

std::unique_ptr<WaypointModel> modelFromCheckpoint(
    const Checkpoint& c, const std::optional<PrecisionConfig>& precision) {
  auto config = modelConfigOf(c);
  if (precision) {
    config.precision = *precision;
    config.checkPrecision();
  }
  auto model = buildSeededModel(config, static_cast<uint64_t>(c.seed));
  if (encoderWeightsHash(*model) != c.encoder_hash)
    throw core::InputError("the encoder weights differ from those the checkpoint was trained on");
  loadStateDict(*model->predictor(), c.predictor);
  return model;
}

std::optional<PrecisionConfig> precisionOverride(const core::ConfigSection& root) {
  if (!root.has("precision")) return std::nullopt;
  return PrecisionConfig::fromConfig(root);
}

namespace {
// A checkpoint's `camera_rig` text: one rig's JSON, a JSON list of them, or "" (none recorded).
std::vector<core::CameraRigConfig> rigsOfJson(const std::string& text) {
  std::vector<core::CameraRigConfig> rigs;
  if (text.empty()) return rigs;
  const auto j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_array())
    for (const auto& r : j) rigs.push_back(core::CameraRigConfig::fromJson(r.dump()));
  else
    rigs.push_back(core::CameraRigConfig::fromJson(text));
  return rigs;
}

// "habitat ... and turtlebot ..." for messages.
std::string describeRigs(const std::vector<core::CameraRigConfig>& rigs) {
  std::string names;
  for (const auto& r : rigs) names += (names.empty() ? "" : " and ") + r.describe();
  return names;
}
}  // namespace

std::vector<core::CameraRigConfig> trainingRigs(const Checkpoint& c) {
  return rigsOfJson(c.camera_rig);
}

RigAdaptation adaptRig(const WaypointModel& model, const Checkpoint& c,
                       const core::CameraRigConfig& rig) {
  RigAdaptation a;
  a.training_rig = c.camera_rig;
  if (!c.camera_rig.empty()) {
    const auto trained = trainingRigs(c);
    a.rig_changed = std::find(trained.begin(), trained.end(), rig) == trained.end();
    const std::string names = describeRigs(trained);
    if (a.rig_changed && model.config().input_adapter == InputAdapter::kExact)
      throw core::InputError(
          "the images come from another camera rig than the checkpoint was trained on (trained: " +
          names + "; now: " + rig.describe() +
          "), and its model.input_adapter is exact; train with input_adapter: resize to feed "
          "other cameras, or render with the training rig");
  }
  model.checkInput(rig);
  a.resize = model.resizesInput(rig);
  return a;
}

DeployedModel loadModelForRig(const fs::path& path, const std::optional<PrecisionConfig>& precision,
                              const core::CameraRigConfig& rig) {
  DeployedModel d;
  {
    const Checkpoint checkpoint = loadCheckpoint(path, OptimizerState::kSkip);
    d.model = modelFromCheckpoint(checkpoint, precision);
    d.adapted = adaptRig(*d.model, checkpoint, rig);
  }
  core::releaseFreedHeap();
  return d;
}

std::string RigAdaptation::toJson(const core::CameraRigConfig& evaluation_rig,
                                  InputAdapter adapter) const {
  return "{\"training\": " + (training_rig.empty() ? std::string("null") : training_rig) +
         ", \"evaluation\": " + evaluation_rig.toJson() +
         ", \"changed\": " + (rig_changed ? "true" : "false") +
         ", \"resized\": " + (resize ? "true" : "false") + ", \"input_adapter\": \"" +
         inputAdapterName(adapter) + "\"}";
}

std::string RigAdaptation::describe(const core::CameraRigConfig& evaluation_rig) const {
  if (!rig_changed && !resize) return "";
  const std::string trained = rig_changed ? describeRigs(rigsOfJson(training_rig)) : "";
  std::string s =
      rig_changed
          ? "another camera rig than training's (trained: " + (trained.empty() ? "?" : trained) +
                "; now: " + evaluation_rig.describe() + ")"
          : "camera " + evaluation_rig.describe();
  if (resize) s += "; input_adapter resizes its views to the encoders' 224 RGB / 256 depth";
  return s;
}

void rejectRetiredRigFlag(const core::ConfigSection& root) {
  if (root.section("eval").has("allow_rig_change"))
    root.section("eval").fail(
        "allow_rig_change",
        "is retired: the checkpoint's model.input_adapter (resize | exact) decides how another "
        "camera's images reach the encoders, the same in every command; delete the key");
}

std::string encoderWeightsHash(const WaypointModel& model) { return model.encoderHash(); }

}  // namespace smartway::model
