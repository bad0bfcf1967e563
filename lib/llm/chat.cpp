#include "llm/chat.h"

#include <nlohmann/json.hpp>

#include "core/base64.h"
#include "core/json_text.h"

namespace smartway::llm {
using nlohmann::ordered_json;

int imageCount(const ChatRequest& request) {
  int n = 0;
  for (const auto& m : request.messages)
    for (const auto& p : m.content) n += p.isImage();
  return n;
}

std::string requestBody(const ChatRequest& request, const RequestOptions& options) {
  ordered_json messages = ordered_json::array();
  for (const auto& m : request.messages) {
    const bool text_only = m.content.size() == 1 && !m.content[0].isImage() && !m.as_parts;
    ordered_json msg{{"role", m.role}};
    if (text_only) {
      msg["content"] = m.content[0].text;  // the plain form every server takes
    } else {
      ordered_json parts = ordered_json::array();
      for (const auto& p : m.content) {
        if (p.isImage())
          parts.push_back(
              {{"type", "image_url"},
               {"image_url",
                {{"url", "data:" + p.mime + ";base64," +
                             core::base64Encode(p.image.data(), p.image.size())},
                 {"detail", core::enumName(kImageDetailNames, options.image_detail)}}}});
        else
          parts.push_back({{"type", "text"}, {"text", p.text}});
      }
      msg["content"] = std::move(parts);
    }
    messages.push_back(std::move(msg));
  }
  ordered_json body{
      {"model", options.model},
      {"messages", std::move(messages)},
      {"temperature", options.temperature},
      {"max_tokens", request.max_tokens > 0 ? request.max_tokens : options.max_tokens}};
  if (request.json_object)
    body["response_format"] = {{"type", "json_object"}};
  else if (options.structured_output && !request.json_schema.empty())
    body["response_format"] = {{"type", "json_schema"},
                               {"json_schema",
                                {{"name", request.schema_name},
                                 {"strict", true},
                                 {"schema", ordered_json::parse(request.json_schema)}}}};
  return body.dump();
}

namespace {
std::string quoteStart(const std::string& body) {
  std::string s = body.substr(0, 160);
  for (auto& ch : s)
    if (ch == '\n' || ch == '\r') ch = ' ';
  return "\"" + s + (body.size() > 160 ? "...\"" : "\"");
}
}  // namespace

ChatReply parseChatResponse(const std::string& body) {
  // A lone surrogate escape, which Python's client keeps, reads as U+FFFD (nlohmann would refuse
  // the whole answer).
  const auto j = nlohmann::json::parse(core::withLoneSurrogatesReplaced(body), nullptr,
                                       /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object())
    throw LlmError(FailureKind::kTransient, 200,
                   "the server's answer is not JSON: " + quoteStart(body));
  ChatReply r;
  const auto choices = j.find("choices");
  if (choices == j.end() || !choices->is_array() || choices->empty() || !(*choices)[0].is_object())
    throw LlmError(FailureKind::kTransient, 200,
                   "the server's answer has no choices: " + quoteStart(body));
  const auto& choice = (*choices)[0];
  const auto message = choice.find("message");
  if (message == choice.end() || !message->is_object())
    throw LlmError(FailureKind::kTransient, 200,
                   "the server's answer has no message: " + quoteStart(body));
  const auto content = message->find("content");
  if (content != message->end() && content->is_string()) {
    r.content = content->get<std::string>();
  } else if (content != message->end() && content->is_array()) {  // some servers return parts
    for (const auto& part : *content)
      if (part.is_object() && part.contains("text") && part["text"].is_string())
        r.content += part["text"].get<std::string>();
  } else {
    const auto refusal = message->find("refusal");
    if (refusal != message->end() && refusal->is_string())
      throw LlmError(FailureKind::kRequest, 200,
                     "the model refused: " + refusal->get<std::string>());
    throw LlmError(FailureKind::kTransient, 200,
                   "the server's message has no text content: " + quoteStart(body));
  }
  const auto finish = choice.find("finish_reason");
  if (finish != choice.end() && finish->is_string()) r.finish_reason = finish->get<std::string>();
  const auto usage = j.find("usage");
  if (usage != j.end() && usage->is_object()) {
    auto count = [&](const char* key) -> int64_t {
      const auto v = usage->find(key);
      return v != usage->end() && v->is_number_integer() && v->get<int64_t>() >= 0
                 ? v->get<int64_t>()
                 : 0;
    };
    r.prompt_tokens = count("prompt_tokens");
    r.completion_tokens = count("completion_tokens");
  }
  return r;
}

std::string errorCodeOf(const std::string& body) {
  const auto j = nlohmann::json::parse(body, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return "";
  const auto e = j.find("error");
  if (e == j.end() || !e->is_object()) return "";
  for (const char* key : {"code", "type"}) {
    const auto v = e->find(key);
    if (v != e->end() && v->is_string() && !v->get<std::string>().empty())
      return v->get<std::string>();
  }
  return "";
}

}  // namespace smartway::llm
