#include "llm/response_cache.h"

#include <openssl/evp.h>
#include <sqlite3.h>

#include <chrono>

#include "core/errors.h"

namespace smartway::llm {

std::string sha256Hex(const std::string& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &length, EVP_sha256(), nullptr) != 1)
    throw core::EnvironmentError("OpenSSL SHA-256 failed");
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < length; ++i) {
    out += kHex[digest[i] >> 4];
    out += kHex[digest[i] & 15];
  }
  return out;
}

namespace {
struct Statement {
  sqlite3_stmt* stmt = nullptr;
  Statement(sqlite3* db, const char* sql) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr) != SQLITE_OK)
      throw core::InputError(std::string("LLM response cache: ") + sqlite3_errmsg(db));
  }
  ~Statement() { sqlite3_finalize(stmt); }
};
}  // namespace

ResponseCache::ResponseCache(const std::filesystem::path& path) : path_(path) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  if (sqlite3_open_v2(path.c_str(), &db_,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw core::EnvironmentError("cannot open the LLM response cache " + path.string() + ": " +
                                 why);
  }
  sqlite3_busy_timeout(db_, 10000);
  char* err = nullptr;
  const char* schema =
      "PRAGMA journal_mode=WAL;"
      "CREATE TABLE IF NOT EXISTS responses (key TEXT PRIMARY KEY, model TEXT NOT NULL, content "
      "TEXT NOT NULL,"
      " finish_reason TEXT NOT NULL, prompt_tokens INTEGER NOT NULL, completion_tokens INTEGER NOT "
      "NULL,"
      " created_unix REAL NOT NULL);";
  if (sqlite3_exec(db_, schema, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string why = err ? err : "unknown error";
    sqlite3_free(err);
    sqlite3_close(db_);
    db_ = nullptr;
    throw core::InputError("LLM response cache " + path.string() + " is not usable (" + why +
                           "); delete it or point llm.cache_file elsewhere");
  }
  // A file with a table of the same name but other columns fails here, not at the first lookup.
  Statement check(db_,
                  "SELECT key, model, content, finish_reason, prompt_tokens, completion_tokens "
                  "FROM responses LIMIT 0");
}

ResponseCache::~ResponseCache() { sqlite3_close(db_); }

std::optional<ChatReply> ResponseCache::find(const std::string& key) const {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement s(db_,
              "SELECT content, finish_reason, prompt_tokens, completion_tokens FROM responses "
              "WHERE key = ?");
  sqlite3_bind_text(s.stmt, 1, key.c_str(), -1, SQLITE_TRANSIENT);
  const int rc = sqlite3_step(s.stmt);
  if (rc == SQLITE_DONE) return std::nullopt;
  if (rc != SQLITE_ROW)
    throw core::EnvironmentError("LLM response cache " + path_.string() + ": " +
                                 sqlite3_errmsg(db_));
  ChatReply r;
  r.content = reinterpret_cast<const char*>(sqlite3_column_text(s.stmt, 0));
  r.finish_reason = reinterpret_cast<const char*>(sqlite3_column_text(s.stmt, 1));
  r.prompt_tokens = sqlite3_column_int64(s.stmt, 2);
  r.completion_tokens = sqlite3_column_int64(s.stmt, 3);
  return r;
}

void ResponseCache::store(const std::string& key, const std::string& model,
                          const ChatReply& reply) {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement s(db_, "INSERT OR REPLACE INTO responses VALUES (?, ?, ?, ?, ?, ?, ?)");
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  sqlite3_bind_text(s.stmt, 1, key.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s.stmt, 2, model.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s.stmt, 3, reply.content.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s.stmt, 4, reply.finish_reason.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int64(s.stmt, 5, reply.prompt_tokens);
  sqlite3_bind_int64(s.stmt, 6, reply.completion_tokens);
  sqlite3_bind_double(s.stmt, 7, now);
  if (sqlite3_step(s.stmt) != SQLITE_DONE)
    throw core::EnvironmentError("cannot write the LLM response cache " + path_.string() + ": " +
                                 sqlite3_errmsg(db_));
}

int64_t ResponseCache::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  Statement s(db_, "SELECT COUNT(*) FROM responses");
  return sqlite3_step(s.stmt) == SQLITE_ROW ? sqlite3_column_int64(s.stmt, 0) : 0;
}

}  // namespace smartway::llm
