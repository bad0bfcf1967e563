#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// Progress line for long loops: "label 120/1000 (12.0%) 34.5 it/s ETA 0:25", logged at most
// every `interval_s` seconds and once at the end.
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace smartway::core {

/// Thread safety: advance() and finish() may be called from several threads (under one lock);
/// done(), rate() and line() are for the thread that owns the loop.
class Progress {
 public:
  Progress(std::string label, int64_t total, std::string unit = "it", double interval_s = 2.0);
  /// Counts `n` more items done; logs when the interval has passed.
  void advance(int64_t n = 1);
  /// Logs the final line (rate over the whole run). Called by the destructor if not before.
  void finish();
  ~Progress();

  int64_t done() const { return done_; }
  /// Items per second since construction.
  double rate() const;
  /// The line as it would be logged now.
  std::string line() const;

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_, unit_;
  int64_t total_, done_ = 0;
  double interval_s_;
  Clock::time_point start_, last_log_;
  bool finished_ = false;
  std::mutex mutex_;
};

/// "1:02:03" / "2:03" for a number of seconds.
std::string formatDuration(double seconds);

}  // namespace smartway::core
