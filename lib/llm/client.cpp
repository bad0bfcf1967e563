#include "llm/client.h"

#include <curl/curl.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "core/config.h"
#include "core/errors.h"
#include "core/stopwatch.h"
#include "llm/response_cache.h"

namespace smartway::llm {
using Clock = core::SteadyClock;

std::map<std::string, Price> defaultPrices() {
  return {{"gpt-4o-2024-08-06", {2.5, 10.0}},
          {"gpt-4o-2024-11-20", {2.5, 10.0}},
          {"gpt-4o", {2.5, 10.0}},
          {"gpt-4o-2024-05-13", {5.0, 15.0}},
          {"gpt-4o-mini", {0.15, 0.6}},
          {"gpt-4o-mini-2024-07-18", {0.15, 0.6}}};
}

ClientConfig ClientConfig::fromConfig(const core::ConfigSection& s) {
  using core::Bounds;
  ClientConfig c;
  c.base_url = s.getString("base_url", c.base_url);
  while (!c.base_url.empty() && c.base_url.back() == '/') c.base_url.pop_back();
  if (c.base_url.rfind("http://", 0) != 0 && c.base_url.rfind("https://", 0) != 0)
    s.fail("base_url", "must start with http:// or https:// (e.g. https://api.openai.com/v1)");
  c.model = s.getString("model", c.model);
  if (c.model.empty()) s.fail("model", "must name a model");
  c.api_key_env = s.getString("api_key_env", c.api_key_env);
  c.temperature = s.getDouble("temperature", c.temperature, Bounds::between(0, 2));
  c.max_tokens = s.getInt("max_tokens", c.max_tokens, Bounds::between(1, 100000));
  c.structured_output = s.getBool("structured_output", c.structured_output);
  c.image_detail = s.getEnum("image_detail", c.image_detail, kImageDetailNames);
  c.image_format = s.getEnum("image_format", c.image_format, kImageFormatNames);
  c.jpeg_quality = s.getInt("jpeg_quality", c.jpeg_quality, Bounds::between(1, 100));
  c.max_images = s.getInt("max_images", c.max_images, Bounds::between(0, 1000));
  c.max_concurrency = s.getInt("max_concurrency", c.max_concurrency, Bounds::between(1, 1024));
  c.connect_timeout_s =
      s.getDouble("connect_timeout_s", c.connect_timeout_s, Bounds::between(1e-3, 600));
  c.timeout_s = s.getDouble("timeout_s", c.timeout_s, Bounds::between(1e-3, 3600));
  c.max_retries = s.getInt("max_retries", c.max_retries, Bounds::between(0, 100));
  c.retry_base_s = s.getDouble("retry_base_s", c.retry_base_s, Bounds::between(1e-4, 600));
  c.retry_max_s = s.getDouble("retry_max_s", c.retry_max_s, Bounds::between(1e-4, 3600));
  c.cache = s.getEnum("cache", CacheMode::kWrite, kCacheModeNames);
  c.cache_file = s.getString("cache_file", c.cache_file);
  const auto prices = s.section("prices");
  for (const auto& model : prices.keys()) {
    const auto p = prices.section(model);
    c.prices[model] = {p.requireDouble("input", Bounds::atLeast(0)),
                       p.requireDouble("output", Bounds::atLeast(0))};
  }
  return c;
}

RequestOptions ClientConfig::requestOptions() const {
  RequestOptions o;
  o.model = model;
  o.temperature = temperature;
  o.max_tokens = max_tokens;
  o.image_detail = image_detail;
  o.structured_output = structured_output;
  return o;
}

Usage& Usage::operator+=(const Usage& o) {
  calls += o.calls;
  cache_hits += o.cache_hits;
  retries += o.retries;
  failures += o.failures;
  prompt_tokens += o.prompt_tokens;
  completion_tokens += o.completion_tokens;
  cost_usd += o.cost_usd;
  latency_s += o.latency_s;
  return *this;
}

namespace {
void initCurlOnce() {
  static const bool ok = curl_global_init(CURL_GLOBAL_DEFAULT) == CURLE_OK;
  if (!ok) throw core::EnvironmentError("libcurl failed to initialise");
}

size_t appendBody(char* data, size_t size, size_t n, void* out) {
  static_cast<std::string*>(out)->append(data, size * n);
  return size * n;
}

// Keeps the Retry-After header (seconds; an HTTP date falls back to the backoff).
size_t readHeader(char* data, size_t size, size_t n, void* out) {
  std::string line(data, size * n);
  std::string lower = line;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char ch) { return std::tolower(ch); });
  if (lower.rfind("retry-after:", 0) == 0) {
    char* end = nullptr;
    const double v = std::strtod(line.c_str() + 12, &end);
    if (end != line.c_str() + 12 && std::isfinite(v) && v >= 0) *static_cast<double*>(out) = v;
  }
  return size * n;
}

std::string errorMessageOf(const std::string& body) {
  const auto j = nlohmann::json::parse(body, nullptr, false);
  if (!j.is_discarded() && j.is_object() && j.contains("error") && j["error"].is_object() &&
      j["error"].contains("message") && j["error"]["message"].is_string())
    return j["error"]["message"].get<std::string>();
  return body.substr(0, 200);
}

struct HttpAnswer {
  CURLcode curl = CURLE_OK;
  long status = 0;
  std::string body;
  double retry_after_s = -1;
  std::string curl_error;
};
}  // namespace

Client::Client(ClientConfig config) : config_(std::move(config)) {
  initCurlOnce();
  if (!config_.api_key_env.empty()) {
    const char* key = std::getenv(config_.api_key_env.c_str());
    if (key && *key)
      api_key_ = key;
    else if (config_.cache != CacheMode::kRead)
      throw core::ConfigError(
          "llm.api_key_env: the environment variable " + config_.api_key_env +
          " is not set; export it (export " + config_.api_key_env +
          "=...), or set llm.api_key_env: \"\" for a local server that needs no key");
  }
  if (config_.cache != CacheMode::kOff)
    cache_ = std::make_unique<ResponseCache>(config_.cache_file);
  if (!config_.prices.count(config_.model))
    spdlog::warn("llm: no price for model {} (llm.prices); cost_usd will be 0", config_.model);
}

Client::~Client() = default;

double Client::costOf(int64_t prompt_tokens, int64_t completion_tokens) const {
  const auto it = config_.prices.find(config_.model);
  if (it == config_.prices.end()) return 0;
  return (static_cast<double>(prompt_tokens) * it->second.input_per_million +
          static_cast<double>(completion_tokens) * it->second.output_per_million) /
         1e6;
}

Usage Client::total() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return total_;
}

CallResult Client::complete(const ChatRequest& request) {
  const auto start = Clock::now();
  if (imageCount(request) > config_.max_images)
    throw LlmError(FailureKind::kRequest, 0,
                   "a request with " + std::to_string(imageCount(request)) +
                       " images exceeds llm.max_images (" + std::to_string(config_.max_images) +
                       ")");
  CallResult r;
  const std::string body = requestBody(request, config_.requestOptions());
  r.request_key = sha256Hex(body);
  Usage u;
  if (cache_) {
    if (auto hit = cache_->find(r.request_key)) {
      r.reply = *hit;
      r.cached = true;
      r.latency_s = core::secondsSince(start);
      u.calls = u.cache_hits = 1;
      u.prompt_tokens = hit->prompt_tokens;
      u.completion_tokens = hit->completion_tokens;
      u.latency_s = r.latency_s;
      std::lock_guard<std::mutex> lock(mutex_);
      total_ += u;
      return r;
    }
    if (config_.cache == CacheMode::kRead)
      throw LlmError(FailureKind::kFatal, 0,
                     "llm.cache: read, and " + config_.cache_file +
                         " has no reply for this request (key " + r.request_key.substr(0, 12) +
                         "...): the prompt, images or parameters differ from the cached run; "
                         "use cache: write to call the server");
  }
  {  // one limit for all workers
    std::unique_lock<std::mutex> lock(mutex_);
    slot_free_.wait(lock, [&] { return in_flight_ < config_.max_concurrency; });
    ++in_flight_;
  }
  struct Release {
    Client* c;
    ~Release() {
      {
        std::lock_guard<std::mutex> lock(c->mutex_);
        --c->in_flight_;
      }
      c->slot_free_.notify_one();
    }
  };
  try {
    Release release{this};
    r.reply = send(body, &r.attempts);
  } catch (const LlmError&) {
    Usage f;
    f.failures = 1;
    std::lock_guard<std::mutex> lock(mutex_);
    total_ += f;
    throw;
  }
  if (cache_) cache_->store(r.request_key, config_.model, r.reply);
  r.latency_s = core::secondsSince(start);
  r.cost_usd = costOf(r.reply.prompt_tokens, r.reply.completion_tokens);
  u.calls = 1;
  u.retries = r.attempts - 1;
  u.prompt_tokens = r.reply.prompt_tokens;
  u.completion_tokens = r.reply.completion_tokens;
  u.cost_usd = r.cost_usd;
  u.latency_s = r.latency_s;
  std::lock_guard<std::mutex> lock(mutex_);
  total_ += u;
  return r;
}

namespace {
// One POST of `body` as JSON, with the config's timeouts; what came back (or why nothing did).
HttpAnswer postJson(const std::string& url, const std::string& body, const std::string& api_key,
                    const ClientConfig& config) {
  HttpAnswer a;
  std::unique_ptr<CURL, decltype(&curl_easy_cleanup)> curl(curl_easy_init(), curl_easy_cleanup);
  if (!curl) throw core::EnvironmentError("libcurl: cannot create a handle");
  curl_slist* headers = nullptr;
  headers = curl_slist_append(headers, "Content-Type: application/json");
  const std::string auth = "Authorization: Bearer " + api_key;
  if (!api_key.empty()) headers = curl_slist_append(headers, auth.c_str());
  char errbuf[CURL_ERROR_SIZE] = {0};
  CURL* h = curl.get();
  curl_easy_setopt(h, CURLOPT_URL, url.c_str());
  curl_easy_setopt(h, CURLOPT_HTTPHEADER, headers);
  curl_easy_setopt(h, CURLOPT_POSTFIELDS, body.data());
  curl_easy_setopt(h, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(body.size()));
  curl_easy_setopt(h, CURLOPT_WRITEFUNCTION, appendBody);
  curl_easy_setopt(h, CURLOPT_WRITEDATA, &a.body);
  curl_easy_setopt(h, CURLOPT_HEADERFUNCTION, readHeader);
  curl_easy_setopt(h, CURLOPT_HEADERDATA, &a.retry_after_s);
  curl_easy_setopt(h, CURLOPT_NOSIGNAL, 1L);  // timeouts without signals: safe in threads
  curl_easy_setopt(h, CURLOPT_CONNECTTIMEOUT_MS,
                   static_cast<long>(config.connect_timeout_s * 1000));
  curl_easy_setopt(h, CURLOPT_TIMEOUT_MS, static_cast<long>(config.timeout_s * 1000));
  curl_easy_setopt(h, CURLOPT_ERRORBUFFER, errbuf);
  a.curl = curl_easy_perform(h);
  curl_easy_getinfo(h, CURLINFO_RESPONSE_CODE, &a.status);
  curl_slist_free_all(headers);
  a.curl_error = errbuf[0] ? errbuf : curl_easy_strerror(a.curl);
  return a;
}

// An HTTP error answer: throws the LlmError of one that no retry can mend, else returns the
// message of a retryable one (429, 408, 5xx).
std::string retryableHttpError(const HttpAnswer& a, const std::string& url,
                               const ClientConfig& config) {
  const int status = static_cast<int>(a.status);
  const std::string code = errorCodeOf(a.body);
  const std::string what =
      "HTTP " + std::to_string(a.status) + " from " + url + ": " + errorMessageOf(a.body);
  if (code == "insufficient_quota")
    throw LlmError(FailureKind::kFatal, status,
                   what +
                       " (insufficient_quota: the account has no credit left; add credit or "
                       "use another key)");
  if (status == 401 || status == 403)
    throw LlmError(FailureKind::kFatal, status,
                   what +
                       " (the server refused the key: check the variable named by llm.api_key_env" +
                       (config.api_key_env.empty() ? std::string(", which is empty")
                                                   : " (" + config.api_key_env + ")") +
                       ")");
  if (status == 404)
    throw LlmError(
        FailureKind::kFatal, status,
        what + " (check llm.base_url, which must end before /chat/completions, and llm.model)");
  if (status == 413)
    throw LlmError(FailureKind::kRequest, status,
                   what +
                       " (the request is too large: lower llm.max_images, the image size or "
                       "llm.jpeg_quality)");
  if (status == 429 || status >= 500 || status == 408) return what;
  throw LlmError(FailureKind::kRequest, status, what);
}

// Exponential backoff with full jitter in [0.5, 1] of the step; Retry-After wins when given.
double backoffSeconds(std::atomic<uint64_t>& jitter_state, int attempt, double retry_after_s,
                      const ClientConfig& config) {
  uint64_t x = jitter_state.fetch_add(0x9e3779b97f4a7c15ull) + 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  const double unit = static_cast<double>((x ^ (x >> 31)) >> 11) / 9007199254740992.0;
  const double wait = std::min(config.retry_max_s, config.retry_base_s * std::pow(2.0, attempt)) *
                      (0.5 + 0.5 * unit);
  return retry_after_s >= 0 ? std::min(config.retry_max_s, retry_after_s) : wait;
}
}  // namespace

ChatReply Client::send(const std::string& body, int* attempts) {
  const std::string url = config_.base_url + "/chat/completions";
  std::string last_error;
  int last_status = 0;
  for (int attempt = 0; attempt <= config_.max_retries; ++attempt) {
    *attempts = attempt + 1;
    const HttpAnswer a = postJson(url, body, api_key_, config_);
    if (a.curl != CURLE_OK) {
      last_status = 0;
      last_error = a.curl == CURLE_OPERATION_TIMEDOUT
                       ? "no answer from " + url +
                             " within llm.timeout_s = " + std::to_string(config_.timeout_s) + " s"
                       : "cannot reach " + url + ": " + a.curl_error + " (check llm.base_url)";
    } else if (a.status == 200) {
      try {
        return parseChatResponse(a.body);
      } catch (const LlmError& e) {
        if (e.kind() != FailureKind::kTransient) throw;
        last_status = 200;
        last_error = e.what();
      }
    } else {
      last_status = static_cast<int>(a.status);
      last_error = retryableHttpError(a, url, config_);
    }
    if (attempt == config_.max_retries) break;
    const double wait = backoffSeconds(jitter_state_, attempt, a.retry_after_s, config_);
    spdlog::debug("llm: {} - retry {} of {} in {:.2f} s", last_error, attempt + 1,
                  config_.max_retries, wait);
    std::this_thread::sleep_for(std::chrono::duration<double>(wait));
  }
  throw LlmError(FailureKind::kTransient, last_status,
                 last_error + " (gave up after " + std::to_string(*attempts) +
                     " attempt(s); llm.max_retries = " + std::to_string(config_.max_retries) + ")");
}

}  // namespace smartway::llm
