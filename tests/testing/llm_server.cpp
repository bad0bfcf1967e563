#include "testing/llm_server.h"

#include <httplib.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <utility>

namespace smartway::testing {

ScriptedReply chatReply(const std::string& content, int prompt_tokens, int completion_tokens) {
  nlohmann::json j{{"id", "chatcmpl-test"},
                   {"object", "chat.completion"},
                   {"choices",
                    {{{"index", 0},
                      {"message", {{"role", "assistant"}, {"content", content}}},
                      {"finish_reason", "stop"}}}},
                   {"usage",
                    {{"prompt_tokens", prompt_tokens},
                     {"completion_tokens", completion_tokens},
                     {"total_tokens", prompt_tokens + completion_tokens}}}};
  return {200, j.dump(), "application/json", 0, {}};
}

LlmTestServer::LlmTestServer(std::vector<ScriptedReply> script)
    : LlmTestServer([script = std::move(script)](const std::string&, int i) {
        return script.at(std::min(static_cast<size_t>(i), script.size() - 1));
      }) {}

LlmTestServer::LlmTestServer(Handler handler, int threads)
    : server_(std::make_unique<httplib::Server>()), handler_(std::move(handler)) {
  server_->new_task_queue = [threads] {
    return new httplib::ThreadPool(static_cast<size_t>(threads));
  };
  server_->Post("/v1/chat/completions",
                [this](const httplib::Request& req, httplib::Response& res) {
                  const int index = count_++;
                  {
                    std::lock_guard<std::mutex> lock(mutex_);
                    bodies_.push_back(req.body);
                    authorizations_.push_back(req.get_header_value("Authorization"));
                  }
                  const ScriptedReply r = handler_(req.body, index);
                  if (r.delay_s > 0)
                    std::this_thread::sleep_for(std::chrono::duration<double>(r.delay_s));
                  res.status = r.status;
                  for (const auto& [k, v] : r.headers) res.set_header(k, v);
                  res.set_content(r.body, r.content_type);
                });
  port_ = server_->bind_to_any_port("127.0.0.1");
  if (port_ <= 0) throw std::runtime_error("LlmTestServer: cannot bind a loopback port");
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  // The socket already listens (bind_to_any_port); wait for the accept loop anyway.
  for (int i = 0; i < 2000 && !server_->is_running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

LlmTestServer::~LlmTestServer() {
  server_->stop();
  if (thread_.joinable()) thread_.join();
}

std::string LlmTestServer::baseUrl() const {
  return "http://127.0.0.1:" + std::to_string(port_) + "/v1";
}

std::vector<std::string> LlmTestServer::bodies() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return bodies_;
}

std::vector<std::string> LlmTestServer::authorizations() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return authorizations_;
}

}  // namespace smartway::testing
