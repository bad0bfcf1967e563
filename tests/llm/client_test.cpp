#include "llm/client.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "core/config.h"
#include "core/errors.h"
#include "core/atomic_file.h"
#include "testing/llm_server.h"
#include "testing/support.h"

namespace smartway::llm {
namespace {
using smartway::testing::chatReply;
using smartway::testing::LlmTestServer;
using smartway::testing::ScriptedReply;
using Clock = std::chrono::steady_clock;

ChatRequest hello() {
  ChatRequest r;
  r.messages.push_back({"user", {ContentPart::ofText("hello")}});
  return r;
}

ClientConfig configFor(const LlmTestServer& server, const smartway::testing::TempDir& dir) {
  ClientConfig c;
  c.base_url = server.baseUrl();
  c.api_key_env = "";
  c.retry_base_s = 0.01;
  c.max_retries = 3;
  c.timeout_s = 5;
  c.cache = CacheMode::kOff;
  c.cache_file = (dir / "cache.sqlite").string();
  return c;
}

// The error complete() raises: its kind and the words its message must hold.
void expectFailure(Client& client, const ChatRequest& request, FailureKind kind,
                   const std::vector<std::string>& words) {
  try {
    client.complete(request);
    ADD_FAILURE() << "no error";
  } catch (const LlmError& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    for (const auto& w : words)
      EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << w << " not in: " << e.what();
  }
}

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

TEST(Client, SendsTheKeyAsBearerAndCountsTokensAndCost) {
  smartway::testing::TempDir dir;
  LlmTestServer server({chatReply("Action: A", 1000000, 100000)});
  auto c = configFor(server, dir);
  c.api_key_env = "SMARTWAY_TEST_KEY";
  c.cache = CacheMode::kWrite;
  ::setenv("SMARTWAY_TEST_KEY", "sk-test-secret-123", 1);
  Client client(c);
  const auto r = client.complete(hello());
  EXPECT_EQ(r.reply.content, "Action: A");
  EXPECT_EQ(server.authorizations().at(0), "Bearer sk-test-secret-123");
  EXPECT_NEAR(r.cost_usd, 2.5 + 1.0, 1e-9);  // gpt-4o-2024-08-06: $2.50 / $10.00 per million
  EXPECT_EQ(client.total().prompt_tokens, 1000000);
  // The key is in no file the client wrote.
  EXPECT_EQ(core::readFile(c.cache_file).find("sk-test-secret"), std::string::npos);
  ::unsetenv("SMARTWAY_TEST_KEY");
}

TEST(Client, AnUnsetKeyVariableIsAConfigErrorNamingIt) {
  smartway::testing::TempDir dir;
  LlmTestServer server({chatReply("x")});
  auto c = configFor(server, dir);
  c.api_key_env = "SMARTWAY_SURELY_UNSET_KEY";
  try {
    Client client(c);
    FAIL();
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("SMARTWAY_SURELY_UNSET_KEY"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(server.requestCount(), 0);
}

TEST(Client, HonoursRetryAfterOn429ThenSucceeds) {
  smartway::testing::TempDir dir;
  ScriptedReply limited{429,
                        R"({"error":{"message":"Rate limit reached","type":"requests"}})",
                        "application/json",
                        0,
                        {{"Retry-After", "0.3"}}};
  LlmTestServer server({limited, chatReply("ok")});
  Client client(configFor(server, dir));
  const auto t = Clock::now();
  const auto r = client.complete(hello());
  EXPECT_GE(secondsSince(t), 0.3);
  EXPECT_EQ(r.reply.content, "ok");
  EXPECT_EQ(r.attempts, 2);
  EXPECT_EQ(client.total().retries, 1);
}

TEST(Client, RetriesServerErrorsMalformedJsonAndHtmlThenSucceeds) {
  smartway::testing::TempDir dir;
  LlmTestServer server({{500, "internal error", "text/plain"},
                        {200, "{\"choices\": [", "application/json"},
                        {200, "<html><body>Bad gateway</body></html>", "text/html"},
                        chatReply("finally")});
  Client client(configFor(server, dir));
  const auto r = client.complete(hello());
  EXPECT_EQ(r.reply.content, "finally");
  EXPECT_EQ(r.attempts, 4);
  EXPECT_EQ(server.requestCount(), 4);
}

TEST(Client, GivesUpAfterMaxRetriesQuotingTheLastAnswer) {
  smartway::testing::TempDir dir;
  LlmTestServer server({{200, "<html>maintenance</html>", "text/html"}});
  auto c = configFor(server, dir);
  c.max_retries = 2;
  Client client(c);
  expectFailure(client, hello(), FailureKind::kTransient, {"maintenance", "3 attempt"});
  EXPECT_EQ(server.requestCount(), 3);
  EXPECT_EQ(client.total().failures, 1);
}

TEST(Client, ASlowAnswerPastTheTimeoutIsRetriedThenReported) {
  smartway::testing::TempDir dir;
  ScriptedReply slow = chatReply("late");
  slow.delay_s = 1.5;
  LlmTestServer server({slow, slow, chatReply("on time")});
  auto c = configFor(server, dir);
  c.timeout_s = 0.4;
  c.max_retries = 1;
  Client client(c);
  expectFailure(client, hello(), FailureKind::kTransient, {"timeout_s"});
  EXPECT_EQ(client.complete(hello()).reply.content, "on time");
}

TEST(Client, AuthQuotaAndNotFoundAreFatalWithoutRetry) {
  smartway::testing::TempDir dir;
  const std::vector<std::pair<ScriptedReply, std::string>> cases = {
      {{401, R"({"error":{"message":"Incorrect API key provided","code":"invalid_api_key"}})"},
       "api_key_env"},
      {{429,
        R"({"error":{"message":"You exceeded your current quota","type":"insufficient_quota","code":"insufficient_quota"}})"},
       "credit"},
      {{404, R"({"error":{"message":"The model does not exist"}})"}, "base_url"},
  };
  for (const auto& [reply, hint] : cases) {
    LlmTestServer server({reply});
    Client client(configFor(server, dir));
    expectFailure(client, hello(), FailureKind::kFatal,
                  {hint, "HTTP " + std::to_string(reply.status)});
    EXPECT_EQ(server.requestCount(), 1) << "retried a final error " << reply.status;
  }
}

TEST(Client, ATooLargeRequestFailsThatRequestOnly) {
  smartway::testing::TempDir dir;
  LlmTestServer server({{413, "Request Entity Too Large", "text/plain"}});
  Client client(configFor(server, dir));
  expectFailure(client, hello(), FailureKind::kRequest, {"max_images"});
  auto c = configFor(server, dir);
  c.max_images = 1;
  Client capped(c);
  ChatRequest two = hello();
  two.messages[0].content.push_back(ContentPart::ofImage({1, 2}, "image/jpeg"));
  two.messages[0].content.push_back(ContentPart::ofImage({3, 4}, "image/jpeg"));
  EXPECT_THROW(capped.complete(two), LlmError);
  EXPECT_EQ(server.requestCount(), 1);  // refused before sending
}

TEST(Client, AWrongBaseUrlSaysWhatCannotBeReached) {
  smartway::testing::TempDir dir;
  int dead_port = 0;
  {
    LlmTestServer gone({chatReply("x")});
    dead_port = gone.port();
  }
  ClientConfig c;
  c.base_url = "http://127.0.0.1:" + std::to_string(dead_port) + "/v1";
  c.api_key_env = "";
  c.cache = CacheMode::kOff;
  c.max_retries = 1;
  c.retry_base_s = 0.01;
  Client client(c);
  expectFailure(client, hello(), FailureKind::kTransient, {"cannot reach", "base_url"});
}

TEST(Client, CacheReplaysWithoutTheServerAndReadModeFailsOnAMiss) {
  smartway::testing::TempDir dir;
  ClientConfig c;
  {
    LlmTestServer server({chatReply("Action: B", 50, 5)});
    c = configFor(server, dir);
    c.cache = CacheMode::kWrite;
    Client client(c);
    EXPECT_FALSE(client.complete(hello()).cached);
    const auto again = client.complete(hello());
    EXPECT_TRUE(again.cached);
    EXPECT_EQ(again.cost_usd, 0);
    EXPECT_EQ(server.requestCount(), 1);
  }
  c.cache = CacheMode::kRead;  // the server is gone: only the cache can answer
  Client replay(c);
  const auto r = replay.complete(hello());
  EXPECT_TRUE(r.cached);
  EXPECT_EQ(r.reply.content, "Action: B");
  EXPECT_EQ(r.reply.prompt_tokens, 50);
  ChatRequest other = hello();
  other.messages[0].content[0].text = "hello again";
  expectFailure(replay, other, FailureKind::kFatal, {"cache: read"});
  // Another parameter is another request.
  c.temperature = 0.5;
  Client warmer(c);
  EXPECT_THROW(warmer.complete(hello()), LlmError);
}

TEST(Client, OneConcurrencyLimitForAllThreads) {
  smartway::testing::TempDir dir;
  std::atomic<int> now{0}, peak{0};
  LlmTestServer server([&](const std::string&, int) {
    const int n = ++now;
    int p = peak;
    while (n > p && !peak.compare_exchange_weak(p, n)) {
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(80));
    --now;
    return chatReply("ok");
  });
  auto c = configFor(server, dir);
  c.max_concurrency = 2;
  Client client(c);
  std::vector<std::thread> threads;
  for (int i = 0; i < 6; ++i) threads.emplace_back([&] { client.complete(hello()); });
  for (auto& t : threads) t.join();
  EXPECT_EQ(server.requestCount(), 6);
  EXPECT_LE(peak.load(), 2);
  EXPECT_EQ(client.total().calls, 6);
}

TEST(Client, ConfigReadsPricesAndRefusesBadValues) {
  const auto cfg = core::Config::fromString(
      "llm:\n  base_url: http://localhost:8000/v1/\n  model: qwen2-vl\n  api_key_env: ''\n"
      "  prices: {qwen2-vl: {input: 0.1, output: 0.2}}\n");
  const auto c = ClientConfig::fromConfig(cfg.root().section("llm"));
  EXPECT_EQ(c.base_url, "http://localhost:8000/v1");
  EXPECT_DOUBLE_EQ(c.prices.at("qwen2-vl").output_per_million, 0.2);
  EXPECT_DOUBLE_EQ(c.prices.at("gpt-4o").input_per_million, 2.5);
  for (const std::string bad : {"llm: {base_url: localhost:8000}", "llm: {cache: maybe}",
                                "llm: {image_detail: ultra}", "llm: {max_concurrency: 0}"}) {
    const auto b = core::Config::fromString(bad);
    EXPECT_THROW(ClientConfig::fromConfig(b.root().section("llm")), core::ConfigError) << bad;
  }
}

}  // namespace
}  // namespace smartway::llm
