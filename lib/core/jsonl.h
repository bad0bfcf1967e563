#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// JSON Lines, the run folders' record files (episodes.jsonl, traces/<episode>.jsonl,
// train/metrics.jsonl): one reader and one writer, so every file has the same rules.
//   Reading: one JSON value a line, empty lines skipped. A last line without its newline is what
//   a kill during an append leaves: it is dropped (and, when asked, cut from the file so the next
//   append starts clean). Any other line that is not JSON, or that the caller's record type
//   refuses, is an InputError naming the file and the line.
//   Writing: whole lines, each flushed to the disk (fsync) before append() returns, from any
//   number of threads.
#include <cstdio>
#include <filesystem>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace smartway::core {

/// What readJsonl does with a torn last line besides skipping it.
enum class TornTail {
  kSkip,      ///< leave the file as it is (readers of a run another process may still write)
  kTruncate,  ///< cut it from the file (the writer that is about to append, on resume)
};

/// Calls `record(value, line_number)` for every line of `path` (none for a missing file).
/// `what` names a record in messages ("an episode record"). A json exception or InputError that
/// `record` throws becomes an InputError "<path> line <n> is not <what>: ...".
void readJsonl(const std::filesystem::path& path, const std::string& what,
               const std::function<void(const nlohmann::json& value, int line)>& record,
               TornTail tail = TornTail::kSkip);
/// Every line's value, in file order.
std::vector<nlohmann::json> readJsonl(const std::filesystem::path& path, const std::string& what,
                                      TornTail tail = TornTail::kSkip);

class JsonlAppender {
 public:
  enum class Open { kAppend, kTruncate };
  /// Opens (creates) `path`. EnvironmentError when it cannot.
  explicit JsonlAppender(const std::filesystem::path& path, Open mode = Open::kAppend);
  ~JsonlAppender();
  JsonlAppender(const JsonlAppender&) = delete;
  JsonlAppender& operator=(const JsonlAppender&) = delete;

  /// Appends `record` as one line and syncs it to the disk. EnvironmentError when the write
  /// fails (a torn line is dropped by the next reader). The kill tests tear a line at the
  /// fault point "append:<file name>" (core/fault.h), half of it written.
  void append(const nlohmann::json& record);

 private:
  std::filesystem::path path_;
  std::string kill_point_;
  std::FILE* file_ = nullptr;
  std::mutex mutex_;
};

}  // namespace smartway::core
