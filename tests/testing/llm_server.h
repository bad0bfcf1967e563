#pragma once
// A real OpenAI-compatible chat server on loopback (cpp-httplib) for tests and benchmarks: it
// answers `POST /v1/chat/completions` with whatever its handler scripts (good replies, 429 with
// Retry-After, 5xx, HTML, malformed JSON, slow answers, 401), records what it was sent, and
// stops when the object dies.
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace httplib {
class Server;
}

namespace smartway::testing {

struct ScriptedReply {
  int status = 200;
  std::string body;
  std::string content_type = "application/json";
  double delay_s = 0;  ///< sleep before answering
  std::map<std::string, std::string> headers;
  ScriptedReply(int status_ = 200, std::string body_ = {},
                std::string content_type_ = "application/json", double delay_s_ = 0,
                std::map<std::string, std::string> headers_ = {})
      : status(status_),
        body(std::move(body_)),
        content_type(std::move(content_type_)),
        delay_s(delay_s_),
        headers(std::move(headers_)) {}
};

/// A chat-completions body whose assistant message is `content`.
ScriptedReply chatReply(const std::string& content, int prompt_tokens = 100,
                        int completion_tokens = 20);

class LlmTestServer {
 public:
  /// Called per request with its body and the 0-based request number.
  using Handler = std::function<ScriptedReply(const std::string& body, int index)>;
  explicit LlmTestServer(Handler handler, int threads = 16);
  /// Replies in order; the last one repeats.
  explicit LlmTestServer(std::vector<ScriptedReply> script);
  ~LlmTestServer();

  std::string baseUrl() const;  ///< http://127.0.0.1:<port>/v1
  int port() const { return port_; }
  int requestCount() const { return count_; }
  std::vector<std::string> bodies() const;
  std::vector<std::string> authorizations() const;  ///< the Authorization header of each request

 private:
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  int port_ = 0;
  std::atomic<int> count_{0};
  Handler handler_;
  mutable std::mutex mutex_;
  std::vector<std::string> bodies_, authorizations_;
};

}  // namespace smartway::testing
