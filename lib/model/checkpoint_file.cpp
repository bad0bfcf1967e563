// Checkpoint files (model/checkpoint.h): written by train_waypoint, read back from anywhere, so
// parsed as outside input: every field's type checked (fuzzed: tests/fuzz/checkpoint_fuzz.cpp).
#include <torch/torch.h>

#include "core/errors.h"
#include "model/checkpoint.h"
#include "model/weights.h"

namespace smartway::model {
namespace fs = std::filesystem;

namespace {
constexpr const char* kCheckpointFormat = "smartway.waypoint_checkpoint.v2";
constexpr const char* kCheckpointFormatV1 =
    "smartway.waypoint_checkpoint.v1";  // optimizer: archive bytes

// A {name: tensor} dict to nest in the checkpoint's dict (as writeTensorDict stores one alone).
c10::Dict<std::string, torch::Tensor> tensorDict(
    const std::map<std::string, torch::Tensor>& tensors) {
  c10::Dict<std::string, torch::Tensor> dict;
  for (const auto& [k, v] : tensors) dict.insert(k, v.detach().cpu().contiguous());
  return dict;
}
}  // namespace

void saveCheckpoint(const fs::path& path, const Checkpoint& c) {
  c10::impl::GenericDict dict(c10::StringType::get(), c10::AnyType::get());
  dict.insert("format", std::string(kCheckpointFormat));
  dict.insert("model_config", c.model_yaml);
  dict.insert("epoch", static_cast<int64_t>(c.epoch));
  dict.insert("predictor", tensorDict(c.predictor));
  dict.insert("optimizer", tensorDict(c.optimizer));
  dict.insert("encoder_hash", c.encoder_hash);
  dict.insert("metrics", c.metrics_json);
  dict.insert("best_value", c.best_value);
  dict.insert("seed", c.seed);
  dict.insert("camera_rig", c.camera_rig);
  writeTorchFile(path, dict);
}

namespace {
std::string unreadable(const std::string& source) {
  return "not a checkpoint (unreadable): " + source;
}

Checkpoint checkpointOf(const torch::IValue& v, const std::string& source,
                        OptimizerState optimizer) {
  if (!v.isGenericDict()) throw core::InputError("not a SmartWay waypoint checkpoint: " + source);
  Checkpoint c;
  try {  // c10::Error: a key or value of the wrong type anywhere in the dict
    const auto d = v.toGenericDict();
    const std::string format =
        d.contains("format") && d.at("format").isString() ? d.at("format").toStringRef() : "";
    if (format != kCheckpointFormat && format != kCheckpointFormatV1)
      throw core::InputError("not a SmartWay waypoint checkpoint (format key): " + source);
    c.format_version = format == kCheckpointFormat ? 2 : 1;
    for (const char* key : {"model_config", "epoch", "predictor", "optimizer", "encoder_hash",
                            "metrics", "best_value", "seed"})
      if (!d.contains(key))
        throw core::InputError("checkpoint " + source + " lacks '" + key +
                               "' (written by another version?)");
    c.model_yaml = d.at("model_config").toStringRef();
    c.epoch = static_cast<int>(d.at("epoch").toInt());
    c.predictor = tensorMapOf(d.at("predictor"), "checkpoint " + source + ": 'predictor' values");
    if (c.format_version >= 2 && optimizer == OptimizerState::kRead)
      c.optimizer = tensorMapOf(d.at("optimizer"), "checkpoint " + source + ": 'optimizer' values");
    c.encoder_hash = d.at("encoder_hash").toStringRef();
    c.metrics_json = d.at("metrics").toStringRef();
    c.best_value = d.at("best_value").toDouble();
    c.seed = d.at("seed").toInt();
    if (d.contains("camera_rig"))
      c.camera_rig = d.at("camera_rig").toStringRef();  // absent in older files
  } catch (const c10::Error& e) {
    throw core::InputError("checkpoint " + source +
                           " has a field of the wrong type: " + e.msg().substr(0, 300));
  }
  return c;
}
}  // namespace

Checkpoint loadCheckpoint(const fs::path& path, OptimizerState optimizer) {
  if (!fs::exists(path)) throw core::InputError("checkpoint not found: " + path.string());
  std::vector<std::string> unread;
  if (optimizer == OptimizerState::kSkip) unread.push_back("optimizer");
  return checkpointOf(unpickleFile(path, unreadable(path.string()), unread), path.string(),
                      optimizer);
}

Checkpoint parseCheckpoint(const std::string& bytes, const std::string& source) {
  return checkpointOf(unpickle(bytes, unreadable(source)), source, OptimizerState::kRead);
}

}  // namespace smartway::model
