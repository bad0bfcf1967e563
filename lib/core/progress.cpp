#include "core/progress.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>

#include "core/stopwatch.h"

namespace smartway::core {

std::string formatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

Progress::Progress(std::string label, int64_t total, std::string unit, double interval_s)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      interval_s_(interval_s),
      start_(Clock::now()),
      last_log_(start_) {}

Progress::~Progress() {
  if (!finished_) finish();
}

double Progress::rate() const {
  const double elapsed = secondsSince(start_);
  return elapsed > 0 ? done_ / elapsed : 0.0;
}

std::string Progress::line() const {
  const double r = rate();
  const double elapsed = secondsSince(start_);
  char buf[256];
  if (total_ > 0) {
    const double eta = r > 0 ? (total_ - done_) / r : NAN;
    std::snprintf(buf, sizeof buf, "%s %lld/%lld (%.1f%%) %.2f %s/s elapsed %s ETA %s",
                  label_.c_str(), static_cast<long long>(done_), static_cast<long long>(total_),
                  100.0 * done_ / total_, r, unit_.c_str(), formatDuration(elapsed).c_str(),
                  formatDuration(eta).c_str());
  } else {
    std::snprintf(buf, sizeof buf, "%s %lld %.2f %s/s elapsed %s", label_.c_str(),
                  static_cast<long long>(done_), r, unit_.c_str(), formatDuration(elapsed).c_str());
  }
  return buf;
}

void Progress::advance(int64_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += n;
  const auto now = Clock::now();
  if (std::chrono::duration<double>(now - last_log_).count() >= interval_s_) {
    last_log_ = now;
    spdlog::info("{}", line());
  }
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  finished_ = true;
  spdlog::info("{} done", line());
}

}  // namespace smartway::core
