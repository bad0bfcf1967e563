#include "llm/chat.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace smartway::llm {
namespace {

TEST(Chat, RequestBodyIsTheOpenAiLayoutWithImagesAsDataUrls) {
  ChatRequest req;
  req.messages.push_back({"system", {ContentPart::ofText("You are a robot.")}});
  req.messages.push_back(
      {"user",
       {ContentPart::ofText("A. forward"), ContentPart::ofImage({'f', 'o', 'o'}, "image/jpeg")}});
  req.json_schema =
      R"({"type":"object","properties":{"action":{"type":"string"}},"required":["action"],"additionalProperties":false})";
  RequestOptions o;
  o.max_tokens = 300;
  const std::string body = requestBody(req, o);
  EXPECT_EQ(
      body,
      R"({"model":"gpt-4o-2024-08-06","messages":[{"role":"system","content":"You are a robot."},)"
      R"({"role":"user","content":[{"type":"text","text":"A. forward"},)"
      R"({"type":"image_url","image_url":{"url":"data:image/jpeg;base64,Zm9v","detail":"low"}}]}],)"
      R"("temperature":0.0,"max_tokens":300,"response_format":{"type":"json_schema","json_schema":{"name":"reply",)"
      R"("strict":true,"schema":{"type":"object","properties":{"action":{"type":"string"}},"required":["action"],)"
      R"("additionalProperties":false}}}})");
  o.structured_output = false;  // servers without json_schema support get no response_format
  EXPECT_EQ(requestBody(req, o).find("response_format"), std::string::npos);
  EXPECT_EQ(imageCount(req), 1);
}

TEST(Chat, ParsesAReplyAndItsUsage) {
  const auto r = parseChatResponse(
      R"({"choices":[{"message":{"role":"assistant","content":"Action: B"},"finish_reason":"stop"}],)"
      R"("usage":{"prompt_tokens":1200,"completion_tokens":35}})");
  EXPECT_EQ(r.content, "Action: B");
  EXPECT_EQ(r.finish_reason, "stop");
  EXPECT_EQ(r.prompt_tokens, 1200);
  EXPECT_EQ(r.completion_tokens, 35);
  // Content as parts (some servers) and no usage block.
  const auto parts = parseChatResponse(
      R"({"choices":[{"message":{"content":[{"type":"text","text":"a"},{"type":"text","text":"b"}]}}]})");
  EXPECT_EQ(parts.content, "ab");
  EXPECT_EQ(parts.prompt_tokens, 0);
}

TEST(Chat, ALoneSurrogateInTheAnswerReadsAsTheReplacementCharacter) {
  // Python's client keeps it in its str; nlohmann alone would refuse the whole answer.
  const auto r = parseChatResponse(
      R"({"choices":[{"message":{"content":"{\"Thought\": \"\ud83d\", \"Action\": \"B\"} \ud83d\ude00"}}]})");
  EXPECT_EQ(r.content, "{\"Thought\": \"\xEF\xBF\xBD\", \"Action\": \"B\"} \xF0\x9F\x98\x80");
}

TEST(Chat, MalformedAnswersAreTransientErrorsQuotingTheBody) {
  for (const std::string bad :
       {"<html><body>502 Bad Gateway</body></html>", "{\"choices\": [", "[]", "{\"choices\":[]}",
        "{\"choices\":[{\"message\":{\"content\":null}}]}", "{\"choices\":[{}]}", ""}) {
    try {
      parseChatResponse(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const LlmError& e) {
      EXPECT_EQ(e.kind(), FailureKind::kTransient) << bad;
      EXPECT_NE(std::string(e.what()).find(bad.substr(0, 10)), std::string::npos) << e.what();
    }
  }
  try {
    parseChatResponse(
        R"({"choices":[{"message":{"content":null,"refusal":"I cannot help with that."}}]})");
    ADD_FAILURE();
  } catch (const LlmError& e) {
    EXPECT_EQ(e.kind(), FailureKind::kRequest);
    EXPECT_NE(std::string(e.what()).find("I cannot help"), std::string::npos);
  }
}

TEST(Chat, ErrorCodeOfAnOpenAiErrorBody) {
  EXPECT_EQ(
      errorCodeOf(
          R"({"error":{"message":"You exceeded your current quota","type":"insufficient_quota","code":"insufficient_quota"}})"),
      "insufficient_quota");
  EXPECT_EQ(errorCodeOf(R"({"error":{"message":"Rate limit","type":"requests","code":null}})"),
            "requests");
  EXPECT_EQ(errorCodeOf("<html>"), "");
}

}  // namespace
}  // namespace smartway::llm
