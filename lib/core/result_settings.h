#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// The settings a resumable run's results were made with (a rule of ours). A rerun into a run
// folder resumes its results; one with other settings would mix two experiments into one
// metrics.json, so it is refused before anything in the folder changes, naming every setting
// that differs. The settings are the resolved config (defaults included) less the keys that
// leave the results alone, with the bytes, not the path, of the files a key names where those
// files can change in place (a retrained checkpoint, regenerated episodes).
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace smartway::core {

class Config;

struct ResultSettingsOptions {
  /// The file or folder in the run folder that holds partial results ("episodes.jsonl",
  /// "shards"); "", absent, empty or a folder without files: nothing to protect, the run starts
  /// over and records its settings.
  std::string results_file;
  /// Other settings are refused (true), or resumed with a warning naming each key (false: a
  /// training run whose learning rate is changed on purpose part-way).
  bool refuse_other_settings = true;
  /// Keys, or whole sections ("episodes.limit", "vis"), that do not change a result: worker and
  /// thread counts, which episodes run, pictures, retries.
  std::vector<std::string> free_keys;
  /// Keys naming a file or folder whose content counts instead of its path (moving the data
  /// keeps a resume; retraining into the same checkpoint path does not). "" or a missing path
  /// counts as its text.
  std::vector<std::string> content_keys;
  /// Files no config key names whose content decides the results all the same (the navmesh
  /// beside each scene's mesh, which eval_vln uses when it is there): setting name -> file,
  /// counted as a content key's file is; a missing file counts as "no file".
  std::map<std::string, std::filesystem::path> content_files;
};

/// The run's settings as "key" -> value text; a content key's value is "<bytes> bytes, fnv1a64
/// <hex>" of the file, hashed in words (Fnv1a64::addWords; a folder: its regular files, by
/// relative name, recursively); then `content_files`, the same way.
std::map<std::string, std::string> resultSettings(const Config& config,
                                                  const ResultSettingsOptions& options);

/// The record of a run folder's settings.
inline constexpr const char* kResultSettingsFile = "result_settings.json";

/// Refuses (InputError, listing every differing key with both values; or warns, as the options
/// say) when `dir` holds partial results made with other settings than `settings`; then records
/// `settings` in DIR/result_settings.json (atomically). Partial results without a record (a
/// folder from before this rule) are kept, with a warning that they could not be checked.
void guardResultSettings(const std::filesystem::path& dir, const ResultSettingsOptions& options,
                         const std::map<std::string, std::string>& settings);

}  // namespace smartway::core
