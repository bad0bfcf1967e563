#include "core/jsonl.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/fault.h"

namespace smartway::core {
namespace fs = std::filesystem;

void readJsonl(const fs::path& path, const std::string& what,
               const std::function<void(const nlohmann::json& value, int line)>& record,
               TornTail tail) {
  if (!fs::exists(path)) return;
  std::string text = readFile(path);
  const auto last_newline = text.rfind('\n');
  const size_t whole = last_newline == std::string::npos ? 0 : last_newline + 1;
  if (whole != text.size()) {
    spdlog::warn("{}: dropping a torn last line ({} bytes) from an interrupted run", path.string(),
                 text.size() - whole);
    if (tail == TornTail::kTruncate) fs::resize_file(path, whole);
    text.resize(whole);
  }
  int line_number = 0;
  for (size_t pos = 0; pos < text.size();) {
    const size_t newline = text.find('\n', pos);
    const std::string_view line(text.data() + pos, newline - pos);
    pos = newline + 1;
    ++line_number;
    if (line.empty()) continue;
    try {
      record(nlohmann::json::parse(line), line_number);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(path.string() + " line " + std::to_string(line_number) + " is not " + what +
                       ": " + e.what());
    } catch (const InputError& e) {  // a record type's own check (a point that is not [x, y, z])
      throw InputError(path.string() + " line " + std::to_string(line_number) + " is not " + what +
                       ": " + e.what());
    }
  }
}

std::vector<nlohmann::json> readJsonl(const fs::path& path, const std::string& what,
                                      TornTail tail) {
  std::vector<nlohmann::json> values;
  readJsonl(
      path, what, [&](const nlohmann::json& value, int) { values.push_back(value); }, tail);
  return values;
}

JsonlAppender::JsonlAppender(const fs::path& path, Open mode)
    : path_(path), kill_point_("append:" + path.filename().string()) {
  file_ = std::fopen(path.c_str(), mode == Open::kAppend ? "ab" : "wb");
  if (!file_) throw EnvironmentError("cannot open " + path.string() + " for appending");
}

JsonlAppender::~JsonlAppender() {
  if (file_) std::fclose(file_);
}

void JsonlAppender::append(const nlohmann::json& record) {
  const std::string line = record.dump() + "\n";
  const size_t half = line.size() / 2;  // two writes, so a kill test can tear a line
  std::lock_guard<std::mutex> lock(mutex_);
  bool ok = std::fwrite(line.data(), 1, half, file_) == half && std::fflush(file_) == 0;
  if (ok) killPoint(kill_point_);
  ok = ok && std::fwrite(line.data() + half, 1, line.size() - half, file_) == line.size() - half &&
       std::fflush(file_) == 0 && ::fsync(fileno(file_)) == 0;
  if (!ok)
    throw EnvironmentError("cannot append to " + path_.string() + ": " + std::strerror(errno) +
                           " (the torn line is dropped when it is read)");
}

}  // namespace smartway::core
