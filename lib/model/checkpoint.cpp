#include "model/checkpoint.h"

#include <torch/torch.h>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/errors.h"
#include "core/hash.h"
#include "model/weights.h"

namespace smartway::model {
namespace fs = std::filesystem;

namespace {
constexpr const char* kCheckpointFormat = "smartway.waypoint_checkpoint.v1";
}

void saveCheckpoint(const fs::path& path, const Checkpoint& c) {
  c10::Dict<std::string, torch::Tensor> weights;
  for (const auto& [k, v] : c.predictor) weights.insert(k, v.detach().cpu().contiguous());
  c10::impl::GenericDict dict(c10::StringType::get(), c10::AnyType::get());
  dict.insert("format", std::string(kCheckpointFormat));
  dict.insert("model_config", c.model_yaml);
  dict.insert("epoch", static_cast<int64_t>(c.epoch));
  dict.insert("predictor", weights);
  const auto opt = torch::from_blob(const_cast<char*>(c.optimizer_state.data()),
                                    {static_cast<int64_t>(c.optimizer_state.size())}, torch::kUInt8).clone();
  dict.insert("optimizer", opt);
  dict.insert("encoder_hash", c.encoder_hash);
  dict.insert("metrics", c.metrics_json);
  dict.insert("best_value", c.best_value);
  dict.insert("seed", c.seed);
  dict.insert("camera_rig", c.camera_rig);
  const auto bytes = torch::pickle_save(dict);
  core::writeFileAtomic(path, std::string_view(bytes.data(), bytes.size()));
}

Checkpoint loadCheckpoint(const fs::path& path) {
  if (!fs::exists(path)) throw core::InputError("checkpoint not found: " + path.string());
  const std::string bytes = core::readFile(path);
  torch::IValue v;
  try {
    v = torch::pickle_load(std::vector<char>(bytes.begin(), bytes.end()));
  } catch (const std::exception&) {
    throw core::InputError("not a checkpoint (unreadable): " + path.string());
  }
  if (!v.isGenericDict()) throw core::InputError("not a SmartWay waypoint checkpoint: " + path.string());
  const auto d = v.toGenericDict();
  if (!d.contains("format") || !d.at("format").isString() || d.at("format").toStringRef() != kCheckpointFormat)
    throw core::InputError("not a SmartWay waypoint checkpoint (format key): " + path.string());
  for (const char* key : {"model_config", "epoch", "predictor", "optimizer", "encoder_hash", "metrics", "best_value", "seed"})
    if (!d.contains(key)) throw core::InputError("checkpoint " + path.string() + " lacks '" + key + "' (written by another version?)");
  Checkpoint c;
  try {
    c.model_yaml = d.at("model_config").toStringRef();
    c.epoch = static_cast<int>(d.at("epoch").toInt());
    for (const auto& item : d.at("predictor").toGenericDict()) c.predictor[item.key().toStringRef()] = item.value().toTensor();
    const auto opt = d.at("optimizer").toTensor().contiguous();
    c.optimizer_state.assign(static_cast<const char*>(opt.data_ptr()), static_cast<size_t>(opt.numel()));
    c.encoder_hash = d.at("encoder_hash").toStringRef();
    c.metrics_json = d.at("metrics").toStringRef();
    c.best_value = d.at("best_value").toDouble();
    c.seed = d.at("seed").toInt();
    if (d.contains("camera_rig")) c.camera_rig = d.at("camera_rig").toStringRef();  // absent in older files
  } catch (const c10::Error& e) {
    throw core::InputError("checkpoint " + path.string() + " has a field of the wrong type: " + e.msg());
  }
  return c;
}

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
