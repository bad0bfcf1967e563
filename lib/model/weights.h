#pragma once
// Layer model: encoders, fusion, transformer, NMS, weight import, checkpoints (LibTorch). Never
// touches the simulator, datasets or any file other than weights and checkpoints.
//
// Weight import: plain `{name: tensor}` dicts saved by Python's torch.save (what
// scripts/export_weights.py writes), read as torch::pickle_load would (see unpickle) and checked
// key by key.
//
// Loading is strict: every parameter and buffer of the module must be in the file with the
// same shape, and every key in the file must be used, except keys the caller names as ignored
// (exact names, or prefixes ending in '.'), e.g. the 12 keys SmartWay's checkpoint carries but
// never uses. Problems are reported by name in one InputError.
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace c10 {
struct IValue;
}
namespace at {
class Tensor;  // torch::Tensor is at::Tensor (a using-declaration in torch)
}
namespace torch {
using at::Tensor;
namespace nn {
class Module;
}
}  // namespace torch

namespace smartway::model {

struct LoadOptions {
  std::string strip_prefix;  ///< removed from file keys first ("actor_critic.net.visual_encoder.")
  std::vector<std::string> ignored;  ///< file keys (or "prefix.") allowed to stay unused
};

struct LoadReport {
  int loaded = 0;
  std::vector<std::string> ignored;  ///< file keys skipped as allowed
};

/// Reads a `{name: tensor}` file. InputError when missing, unreadable or not such a dict.
std::map<std::string, torch::Tensor> readTensorDict(const std::filesystem::path& path);
/// readTensorDict on a file's bytes; `source` names it in errors.
std::map<std::string, torch::Tensor> parseTensorDict(const std::string& bytes,
                                                     const std::string& source);
/// torch::pickle_load of a file's bytes (torch.save's zip format), checked as outside input: the
/// archive and pickle (checkTorchArchive), each storage against its record, each tensor inside
/// its storage, each record against its zip CRC. InputError `what` + why otherwise.
c10::IValue unpickle(std::string_view bytes, const std::string& what);
/// unpickle of a file, read in place (core::MappedFile): each storage's bytes leave memory once
/// copied into its tensor, so a file costs its tensors, not twice its size, while it loads. The
/// values of the top-level dict's `unread` keys are None: their records are never read (a
/// checkpoint's AdamW state, for a model that only runs).
c10::IValue unpickleFile(const std::filesystem::path& path, const std::string& what,
                         const std::vector<std::string>& unread = {});
/// Writes `value` to `path` as torch.save does (the bytes of torch::pickle_save), atomically, with
/// each tensor's storage streamed to the file: pickle_save builds the whole file in a growing
/// buffer first, which held a 197 MB training checkpoint up to twice over in memory.
void writeTorchFile(const std::filesystem::path& path, const c10::IValue& value);
/// Writes a `{name: tensor}` file that Python's torch.load reads (atomically).
void writeTensorDict(const std::filesystem::path& path,
                     const std::map<std::string, torch::Tensor>& tensors);
/// The `{name: tensor}` map of an unpickled value; InputError "`what` are not a {name: tensor}
/// dict" or "`what` hold a non-tensor entry" otherwise.
std::map<std::string, torch::Tensor> tensorMapOf(const c10::IValue& value, const std::string& what);

/// Copies the tensors into `module`'s parameters and buffers; InputError listing missing,
/// unexpected and shape-mismatched keys.
LoadReport loadStateDict(torch::nn::Module& module,
                         const std::map<std::string, torch::Tensor>& tensors,
                         const LoadOptions& options = {});
LoadReport loadStateDict(torch::nn::Module& module, const std::filesystem::path& path,
                         const LoadOptions& options = {});

/// The module's parameters and buffers by name (for saving).
std::map<std::string, torch::Tensor> stateDict(const torch::nn::Module& module);

/// The 12 keys of the SmartWay checkpoint that its forward never uses.
const std::vector<std::string>& smartwayUnusedKeys();

}  // namespace smartway::model
