#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// The shape every app shares: --config FILE, --set KEY=VALUE (repeatable), --out DIR (the run
// folder), --threads N (default: all cores), --log-level. An app's main is one call:
//
//   int main(int argc, char** argv) {
//     return smartway::core::runApp("train_waypoint", "Train the waypoint predictor", argc, argv,
//         [](smartway::core::AppFlags& flags) { /* extra flags */ },
//         [](smartway::core::Run& run) { /* the job */ return 0; });
//   }
//
// runApp maps errors to exit codes: bad input (InputError, CLI errors) 2, anything else 1.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/result_settings.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace smartway::core {

struct CommonOptions {
  std::string config_path;             ///< --config; empty: built-in defaults
  std::vector<std::string> overrides;  ///< --set KEY=VALUE, applied in order
  std::string out_dir;                 ///< --out; empty: no run folder
  int threads = 0;                     ///< --threads; 0 = all cores
  std::string log_level = "info";      ///< --log-level: trace, debug, info, warn, error
  bool out_is_file = false;            ///< the app's --out names one output file, not a run folder
};

/// A started run: the loaded config, the run folder and the thread count in effect. A run folder
/// has one writer: the Run holds an advisory lock on DIR/.lock (flock, released by the kernel when
/// the process ends, so a killed run leaves no stale lock); a second process on the same folder
/// gets an InputError naming the holder's pid. Processes the holder starts itself (data-parallel
/// workers) share its folder.
class Run {
 public:
  Run(const CommonOptions& options, std::string app_name);
  ~Run();
  Run(const Run&) = delete;
  Run& operator=(const Run&) = delete;

  const Config& config() const { return config_; }
  ConfigSection root() const { return config_.root(); }
  /// The run folder ("" when --out was not given; the output file for out_is_file apps).
  const std::filesystem::path& outDir() const { return out_dir_; }
  bool hasOutDir() const { return !out_dir_.empty(); }
  int threads() const { return threads_; }
  const std::string& appName() const { return app_name_; }

  /// Rejects keys nobody read, then writes DIR/config.yaml (the values actually used).
  void finishConfig();
  /// The same for an app whose run folder resumes: first refuses partial results made with
  /// other settings (core/result_settings.h), so config.yaml keeps describing them.
  void finishConfig(const ResultSettingsOptions& resumed_results);

 private:
  void finishConfigGuarding(const ResultSettingsOptions* resumed_results);  // null: no guard
  std::string app_name_;
  Config config_;
  std::filesystem::path out_dir_;
  bool out_is_file_ = false;
  int threads_ = 1;
  int lock_fd_ = -1;
};

/// A command-line flag that is a config value: `--limit 5` is `--set episodes.limit=5`, applied
/// after every --set, so the run folder's config.yaml records it with everything else that
/// changes the results. `is_switch`: a flag without a value, `key=true` when given.
struct ConfigFlag {
  std::string flag, key, help;
  bool is_switch = false;
};

/// An app's own flags, declared in runApp's `add_flags` and parsed with the common ones. CLI11
/// stays behind it, in run.cpp: its header costs every app about 9 s to compile at -O3.
///   flags.option("--batch", batch, "Batch size").range(1, 1024);
///   flags.option("--state", state, "The state file").required();
class AppFlags {
 public:
  explicit AppFlags(CLI::App& cli) : cli_(cli) {}
  /// --name VALUE.
  AppFlags& option(const std::string& name, std::string& value, const std::string& help);
  AppFlags& option(const std::string& name, std::filesystem::path& value, const std::string& help);
  AppFlags& option(const std::string& name, int& value, const std::string& help);
  AppFlags& option(const std::string& name, std::int64_t& value, const std::string& help);
  AppFlags& option(const std::string& name, std::uint64_t& value, const std::string& help);
  AppFlags& option(const std::string& name, double& value, const std::string& help);
  /// --name without a value sets `value` to true; "!--name" sets it to false.
  AppFlags& flag(const std::string& name, bool& value, const std::string& help);
  /// The flag declared last must be given.
  AppFlags& required();
  /// The flag declared last must lie in [min, max] (a parse error, exit 2, otherwise).
  AppFlags& range(std::int64_t min, std::int64_t max);

 private:
  template <class T>  // defined in run.cpp, the one place CLI11's header is included
  AppFlags& addOption(const std::string& name, T& value, const std::string& help);

  CLI::App& cli_;
  CLI::Option* last_ = nullptr;
};

/// Parses the CLI (common flags, `config_flags`, and those `add_flags` adds), starts the Run and
/// calls `body`. With `out_is_file` the app's --out names its one output file (no run folder,
/// console log).
int runApp(const std::string& name, const std::string& description, int argc, char** argv,
           const std::function<void(AppFlags&)>& add_flags, const std::function<int(Run&)>& body,
           bool out_is_file = false, const std::vector<ConfigFlag>& config_flags = {});

/// Where a thread count goes besides core's own users (the renderer's and builders' pools): the
/// layer that owns LibTorch registers LibTorch's intra-op pool here (model/torch_threads.cpp,
/// whose object every torch binary links, cmake/SmartwayHelpers.cmake), so core never links
/// LibTorch. Returns the count the sink put in effect.
using ThreadCountSink = int (*)(int threads);
void setThreadCountSink(ThreadCountSink sink);

/// Resolves a thread count (0 means all cores; InputError below 0) and hands it to the sink, if
/// one is registered. Returns the count in effect.
int applyThreadCount(int threads);

/// Console logging at `level`, plus `log_file` when not empty. Throws InputError for a bad level.
void setupLogging(const std::string& level, const std::filesystem::path& log_file = {});

}  // namespace smartway::core
