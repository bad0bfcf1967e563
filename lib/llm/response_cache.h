#pragma once
// Layer llm: an OpenAI-compatible chat client (requests, retries, response cache, cost). Never
// knows about navigation, scenes or networks.
//
// The response cache: an SQLite file mapping the SHA-256 of a request body (model, messages,
// images, parameters: everything sent except the key) to the reply, so a rerun replays for free
// and gives the same trajectory. WAL mode; several processes may share one file.
//
// Thread safety: every method may be called from several threads (one connection, a mutex).
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>

#include "llm/chat.h"

struct sqlite3;

namespace smartway::llm {

/// Lower-case hex SHA-256 of `bytes`.
std::string sha256Hex(const std::string& bytes);

class ResponseCache {
 public:
  /// Opens (creating folders and the table) `path`. EnvironmentError when it cannot; InputError
  /// when the file is not an SQLite database or has another table layout.
  explicit ResponseCache(const std::filesystem::path& path);
  ~ResponseCache();
  ResponseCache(const ResponseCache&) = delete;
  ResponseCache& operator=(const ResponseCache&) = delete;

  std::optional<ChatReply> find(const std::string& key) const;
  void store(const std::string& key, const std::string& model, const ChatReply& reply);
  int64_t size() const;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
  mutable std::mutex mutex_;
};

}  // namespace smartway::llm
