// Checkpoint files (model/checkpoint.h): written by train_waypoint, read back from anywhere, so
// parsed as outside input: every field's type checked (fuzzed: tests/fuzz/checkpoint_fuzz.cpp).
#include <torch/torch.h>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "model/checkpoint.h"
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
  return parseCheckpoint(core::readFile(path), path.string());
}

Checkpoint parseCheckpoint(const std::string& bytes, const std::string& source) {
  const torch::IValue v = unpickle(bytes, "not a checkpoint (unreadable): " + source);
  if (!v.isGenericDict()) throw core::InputError("not a SmartWay waypoint checkpoint: " + source);
  Checkpoint c;
  try {  // c10::Error: a key or value of the wrong type anywhere in the dict
    const auto d = v.toGenericDict();
    if (!d.contains("format") || !d.at("format").isString() || d.at("format").toStringRef() != kCheckpointFormat)
      throw core::InputError("not a SmartWay waypoint checkpoint (format key): " + source);
    for (const char* key : {"model_config", "epoch", "predictor", "optimizer", "encoder_hash", "metrics", "best_value", "seed"})
      if (!d.contains(key)) throw core::InputError("checkpoint " + source + " lacks '" + key + "' (written by another version?)");
    c.model_yaml = d.at("model_config").toStringRef();
    c.epoch = static_cast<int>(d.at("epoch").toInt());
    for (const auto& item : d.at("predictor").toGenericDict()) c.predictor[item.key().toStringRef()] = item.value().toTensor();
    const auto opt = d.at("optimizer").toTensor();
    if (opt.scalar_type() != torch::kByte || opt.dim() != 1)
      throw core::InputError("checkpoint " + source + ": 'optimizer' is not a 1-D uint8 tensor");
    const auto bytes_of_opt = opt.contiguous();
    c.optimizer_state.assign(static_cast<const char*>(bytes_of_opt.data_ptr()), static_cast<size_t>(bytes_of_opt.numel()));
    c.encoder_hash = d.at("encoder_hash").toStringRef();
    c.metrics_json = d.at("metrics").toStringRef();
    c.best_value = d.at("best_value").toDouble();
    c.seed = d.at("seed").toInt();
    if (d.contains("camera_rig")) c.camera_rig = d.at("camera_rig").toStringRef();  // absent in older files
  } catch (const c10::Error& e) {
    throw core::InputError("checkpoint " + source + " has a field of the wrong type: " + e.msg().substr(0, 300));
  }
  return c;
}

}  // namespace smartway::model
