#pragma once
// Layer llm: an OpenAI-compatible chat client (requests, retries, response cache, cost). Never
// knows about navigation, scenes or networks.
//
// The client for `POST {base_url}/chat/completions` (OpenAI, vLLM, llama.cpp server, Ollama),
// over libcurl. Retries 429, 5xx, connection errors, timeouts and malformed bodies with
// exponential backoff and jitter, honouring Retry-After; never retries 400/401/403/404/413 or
// insufficient_quota, whose errors say what to fix. One concurrency limit for all callers. The
// API key is read from the environment variable `api_key_env` and never written anywhere (not
// in configs, logs, caches, traces or results). Token usage and cost per call and in total.
//
// Thread safety: one Client is shared by all workers; complete() may be called concurrently.
#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "llm/chat.h"

namespace smartway::core {
class ConfigSection;
}

namespace smartway::llm {

class ResponseCache;

enum class CacheMode {
  kWrite,  ///< replay a cached reply, else call the server and store its reply (default)
  kRead,   ///< replay only: a miss is a fatal error, the server is never called
  kOff,    ///< always call, store nothing
};
inline constexpr core::EnumName<CacheMode> kCacheModeNames[] = {
    {CacheMode::kWrite, "write"},
    {CacheMode::kRead, "read"},
    {CacheMode::kOff, "off"},
};

/// How candidate images are encoded for the request.
enum class ImageFormat { kJpeg, kPng };
inline constexpr core::EnumName<ImageFormat> kImageFormatNames[] = {
    {ImageFormat::kJpeg, "jpeg"},
    {ImageFormat::kPng, "png"},
};

/// US dollars per million tokens.
struct Price {
  double input_per_million = 0, output_per_million = 0;
};
/// OpenAI's list prices for the gpt-4o family (the models the paper used).
std::map<std::string, Price> defaultPrices();

struct ClientConfig {
  std::string base_url = "https://api.openai.com/v1";  ///< up to, not including, /chat/completions
  std::string model = "gpt-4o-2024-08-06";
  std::string api_key_env =
      "OPENAI_API_KEY";           ///< variable holding the key; "" sends none (local servers)
  double temperature = 0;         ///< [0, 2]
  int max_tokens = 1000;          ///< completion tokens, [1, 100000]
  bool structured_output = true;  ///< JSON schema via response_format (gpt-4o-2024-08-06 and later)
  ImageDetail image_detail = ImageDetail::kLow;  ///< low (85 tokens an image on gpt-4o)
  ImageFormat image_format = ImageFormat::kJpeg;
  int jpeg_quality = 85;          ///< [1, 100]
  int max_images = 20;            ///< per request (MapGPT's cap), [0, 1000]
  int max_concurrency = 8;        ///< requests in flight for the whole process, [1, 1024]
  double connect_timeout_s = 10;  ///< (0, 600]
  double timeout_s = 120;         ///< whole request, (0, 3600]
  int max_retries = 5;            ///< retries after the first try, [0, 100]
  double retry_base_s = 1.0;      ///< first backoff; doubles each retry, (0, 600]
  double retry_max_s = 60.0;      ///< cap on one wait (Retry-After too), (0, 3600]
  CacheMode cache = CacheMode::kWrite;
  std::string cache_file = "data/cache/llm_responses.sqlite";
  std::map<std::string, Price> prices = defaultPrices();  ///< per model

  /// Reads the `llm` section; `prices: {model: {input: usd, output: usd}}` adds to the defaults.
  static ClientConfig fromConfig(const core::ConfigSection& section);
  RequestOptions requestOptions() const;
  /// The MIME type of image_format.
  std::string imageMime() const {
    return image_format == ImageFormat::kPng ? "image/png" : "image/jpeg";
  }
  /// The file extension of image_format (for core::encodeRgb and trace files).
  const char* imageExtension() const { return image_format == ImageFormat::kPng ? ".png" : ".jpg"; }
};

/// Usage summed over calls.
struct Usage {
  int64_t calls = 0, cache_hits = 0, retries = 0, failures = 0;
  int64_t prompt_tokens = 0, completion_tokens = 0;
  double cost_usd = 0, latency_s = 0;
  Usage& operator+=(const Usage& other);
};

struct CallResult {
  ChatReply reply;
  bool cached = false;
  int attempts = 0;         ///< HTTP attempts (0 for a cache hit)
  double latency_s = 0;     ///< wall time of complete(), waits and retries included
  double cost_usd = 0;      ///< 0 for a cache hit
  std::string request_key;  ///< SHA-256 of the request body
};

class Client {
 public:
  /// ConfigError when `api_key_env` names an unset variable (unless cache: read).
  explicit Client(ClientConfig config);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  /// Sends the request (or replays it from the cache). LlmError on failure; see FailureKind.
  CallResult complete(const ChatRequest& request);
  Usage total() const;
  const ClientConfig& config() const { return config_; }
  /// The cost of a call with these token counts under this config's prices (0 when unpriced).
  double costOf(int64_t prompt_tokens, int64_t completion_tokens) const;

 private:
  ChatReply send(const std::string& body, int* attempts);

  ClientConfig config_;
  std::string api_key_;
  std::unique_ptr<ResponseCache> cache_;
  mutable std::mutex mutex_;
  std::condition_variable slot_free_;
  int in_flight_ = 0;
  Usage total_;
  std::atomic<uint64_t> jitter_state_{0x9e3779b97f4a7c15ull};
};

}  // namespace smartway::llm
