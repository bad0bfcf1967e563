#pragma once
// Layer llm: an OpenAI-compatible chat client (requests, retries, response cache, cost). Never
// knows about navigation, scenes or networks.
//
// The chat-completions wire format as pure functions: a request (text and images) to the
// JSON body of `POST /chat/completions`, and a response body to its reply text and token usage.
// No I/O here, so the parsers can be fuzzed and golden-tested.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/enum_names.h"

namespace smartway::llm {

/// Why a request failed, which decides what the caller does next.
enum class FailureKind {
  kTransient,  ///< 429, 5xx, connection errors, timeouts, malformed bodies: retried, then this
  kRequest,    ///< this request cannot succeed (400, 413 too large): fail the episode, run the rest
  kFatal,      ///< no request can succeed (401, 403, 404, insufficient_quota, a cache miss under
               ///< `cache: read`): stop the run and say what to fix
};
inline constexpr core::EnumName<FailureKind> kFailureKindNames[] = {
    {FailureKind::kTransient, "transient"},
    {FailureKind::kRequest, "request"},
    {FailureKind::kFatal, "fatal"},
};
inline const char* failureKindName(FailureKind kind) {
  return core::enumName(kFailureKindNames, kind);
}

/// How closely the model looks at an image (OpenAI's `detail`): low is 85 tokens on gpt-4o.
enum class ImageDetail { kLow, kHigh, kAuto };
inline constexpr core::EnumName<ImageDetail> kImageDetailNames[] = {
    {ImageDetail::kLow, "low"},
    {ImageDetail::kHigh, "high"},
    {ImageDetail::kAuto, "auto"},
};

class LlmError : public std::runtime_error {
 public:
  LlmError(FailureKind kind, int http_status, const std::string& what)
      : std::runtime_error(what), kind_(kind), http_status_(http_status) {}
  FailureKind kind() const { return kind_; }
  int httpStatus() const { return http_status_; }  ///< 0 when no HTTP answer came

 private:
  FailureKind kind_;
  int http_status_;
};

/// One part of a message: text, or an encoded image.
struct ContentPart {
  std::string text;            ///< used when `image` is empty
  std::vector<uint8_t> image;  ///< the encoded image bytes (JPEG or PNG)
  std::string mime;            ///< image/jpeg or image/png
  static ContentPart ofText(std::string text) { return {std::move(text), {}, {}}; }
  static ContentPart ofImage(std::vector<uint8_t> bytes, std::string mime) {
    return {{}, std::move(bytes), std::move(mime)};
  }
  bool isImage() const { return !image.empty(); }
};

struct Message {
  std::string role;  ///< system, user or assistant
  std::vector<ContentPart> content;
  bool as_parts = false;  ///< send a list of parts even for one text (SmartWay's user message)
};

struct ChatRequest {
  std::vector<Message> messages;
  /// A JSON schema (as JSON text) for `response_format: json_schema`, or empty for free text.
  std::string json_schema;
  std::string schema_name = "reply";
  bool json_object = false;  ///< `response_format: {"type": "json_object"}` (no schema; SmartWay's)
  int max_tokens = 0;        ///< > 0: this request's cap instead of RequestOptions::max_tokens
};

/// What a request is sent with (from llm::ClientConfig).
struct RequestOptions {
  std::string model = "gpt-4o-2024-08-06";
  double temperature = 0;
  int max_tokens = 1000;
  ImageDetail image_detail = ImageDetail::kLow;
  bool structured_output = true;  ///< send the schema as response_format when there is one
};

/// The JSON body (compact, keys in a fixed order, so equal requests give equal bytes: the
/// response cache hashes it). Images become `data:<mime>;base64,...` URLs.
std::string requestBody(const ChatRequest& request, const RequestOptions& options);

struct ChatReply {
  std::string content;  ///< the assistant message's text
  std::string finish_reason;
  int64_t prompt_tokens = 0, completion_tokens = 0;
};

/// Parses a chat-completions response body. LlmError (kTransient: a proxy's HTML page or a
/// truncated body may be temporary) when it is not JSON or has no message; the message quotes
/// the start of the body.
ChatReply parseChatResponse(const std::string& body);

/// The `error.code` / `error.type` of an error body ("insufficient_quota"), or "".
std::string errorCodeOf(const std::string& body);

/// The number of images in a request.
int imageCount(const ChatRequest& request);

}  // namespace smartway::llm
