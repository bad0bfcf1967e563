#pragma once
// Layer model: encoders, fusion, transformer, NMS, weight import, checkpoints (LibTorch). Never
// touches the simulator, datasets or any file other than weights and checkpoints.
//
// Checkpoints of a trained waypoint predictor, and the model
// they describe, so every layer above `model` (train, nav, the apps) loads one the same way.
//
// A checkpoint is a pickled dict that Python's torch.load reads: format, model config (YAML),
// epoch, predictor weights {name: tensor} (fp32), optimizer state {name: tensor}, encoder hash,
// metrics (JSON), best value, seed, camera rig of the training data (JSON): data only, read with
// the checks of model::unpickle. Files are written atomically. Format v1 (older files) kept the
// optimizer state as a LibTorch (TorchScript) archive; it still loads, without that state.
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "core/camera_rig.h"
#include "core/config.h"
#include "model/waypoint_model.h"

namespace smartway::model {

struct Checkpoint {
  std::string model_yaml;  ///< the resolved `model:` section
  int epoch = 0;
  std::map<std::string, torch::Tensor> predictor;
  std::map<std::string, torch::Tensor>
      optimizer;             ///< AdamW state, "<parameter>/<field>" (train/trainer.cpp)
  std::string encoder_hash;  ///< encoderWeightsHash of the encoders it was trained on
  std::string metrics_json;
  double best_value = 0;
  int64_t seed = 0;  ///< the torch seed random-init encoders were built with
  /// CameraRigConfig JSON of the training data, a JSON list of them when training took several
  /// rigs ("" = unknown, older files; `{}` lets an aggregate initializer leave it out unwarned).
  std::string camera_rig{};
  int format_version =
      2;  ///< as read; 1: an older file, `optimizer` left empty (its archive is not read)
};

/// Writes atomically (temp file + rename).
void saveCheckpoint(const std::filesystem::path& path, const Checkpoint& checkpoint);
/// Whether loadCheckpoint reads the AdamW state: resuming training needs it, running the model
/// does not (131 MB of the 20-house training's 197 MB checkpoint, never read with kSkip).
enum class OptimizerState { kRead, kSkip };
/// InputError for a missing file or one that is not a SmartWay waypoint checkpoint. Read in place
/// (model::unpickleFile): loading costs the tensors, not the tensors and the file's bytes. With
/// OptimizerState::kSkip, `optimizer` is left empty.
Checkpoint loadCheckpoint(const std::filesystem::path& path,
                          OptimizerState optimizer = OptimizerState::kRead);
/// loadCheckpoint on a file's bytes; `source` names it in errors.
Checkpoint parseCheckpoint(const std::string& bytes, const std::string& source);

/// The model config stored in a checkpoint (random encoders are re-created from `seed`).
WaypointModelConfig modelConfigOf(const Checkpoint& checkpoint);

/// Seeds torch and builds the model, so random-init encoders are the same in every process.
std::unique_ptr<WaypointModel> buildSeededModel(const WaypointModelConfig& config, uint64_t seed);

/// The trained model of a checkpoint: its config, its encoders (weight files or re-seeded random
/// init; InputError unless they hash as in training) and its predictor weights. `precision`, where
/// given, replaces the checkpoint's (an evaluation's `precision` section: the same weights at
/// another precision, e.g. `rgb: int8`); InputError where it does not fit the encoders.
std::unique_ptr<WaypointModel> modelFromCheckpoint(
    const Checkpoint& checkpoint, const std::optional<PrecisionConfig>& precision = std::nullopt);
/// An evaluation config's `precision` section (PrecisionConfig::fromConfig), if it has one.
std::optional<PrecisionConfig> precisionOverride(const core::ConfigSection& root);

/// What a checkpoint's input_adapter (WaypointModelConfig) does with the images of `rig`, the
/// camera they come from (the paper trains on the habitat camera and deploys on the TurtleBot's).
/// The same rule runs in training (the rig of the training data), eval_waypoint, eval_vln,
/// navigate_step and the export: one rule, recorded in the checkpoint, not a per-command flag.
struct RigAdaptation {
  bool rig_changed = false;  ///< `rig` differs from the training data's rig
  bool resize = false;       ///< views are resized to WaypointModel::inputSize() in encode()
  std::string training_rig;  ///< JSON, "" when the checkpoint does not say (older files)

  /// {"training": rig or null, "evaluation": `rig`, "changed", "resized", "input_adapter"} as
  /// JSON text, the `camera_rig` entry of eval_waypoint's and eval_vln's metrics.json.
  std::string toJson(const core::CameraRigConfig& evaluation_rig, InputAdapter adapter) const;
  /// One line for the log when the rig changed or views are resized; "" otherwise.
  std::string describe(const core::CameraRigConfig& evaluation_rig) const;
};
/// The rigs a checkpoint was trained on (none for older files).
std::vector<core::CameraRigConfig> trainingRigs(const Checkpoint& checkpoint);

/// InputError naming both rigs when the rig differs from every one of training's and the adapter is `exact`,
/// or when this rig's views cannot reach the encoders (WaypointModel::checkInput).
RigAdaptation adaptRig(const WaypointModel& model, const Checkpoint& checkpoint,
                       const core::CameraRigConfig& rig);

/// A checkpoint's model, ready to run on `rig`'s images: what eval_waypoint, eval_vln and
/// navigate_step start from.
struct DeployedModel {
  std::unique_ptr<WaypointModel> model;
  RigAdaptation adapted;
};
/// loadCheckpoint without the AdamW state, modelFromCheckpoint and adaptRig in one; then the
/// checkpoint's own copy of the weights goes back to the OS (core::releaseFreedHeap) instead of
/// staying in the process's peak (README "Cost as the work grows").
DeployedModel loadModelForRig(const std::filesystem::path& path,
                              const std::optional<PrecisionConfig>& precision,
                              const core::CameraRigConfig& rig);

/// ConfigError for `eval.allow_rig_change`, the per-command flag input_adapter replaced (named
/// so an old config learns where the rule went, instead of an unknown-key error).
void rejectRetiredRigFlag(const core::ConfigSection& root);

/// FNV-1a 64 of the encoders' parameter and buffer bytes (as float), as 16 hex digits: which
/// encoder weights a checkpoint or a feature cache belongs to.
std::string encoderWeightsHash(const WaypointModel& model);

}  // namespace smartway::model
