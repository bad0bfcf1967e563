#include "runs/robot_state.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/errors.h"

namespace smartway::runs {
namespace {

// The InputError's message for `line`, or "" when it parses.
std::string refusal(const std::string& line) {
  try {
    parseStepRequest(line);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(StepRequest, EveryFieldAndOnlyThoseParse) {
  const auto r = parseStepRequest(
      R"({"images": "/p", "state": "/s.json", "instruction": "go", "trace": "/t"})");
  EXPECT_EQ(r.images, "/p");
  EXPECT_EQ(r.state, "/s.json");
  EXPECT_EQ(r.instruction, "go");
  EXPECT_EQ(r.trace, "/t");
  const auto later = parseStepRequest(R"({"state": "/s.json", "images": "/p"})");
  EXPECT_TRUE(later.instruction.empty() && later.trace.empty());
}

TEST(StepRequest, BadLinesAreRefusedByName) {
  EXPECT_NE(refusal("not json").find("one JSON object per line"), std::string::npos);
  EXPECT_NE(refusal("[1, 2]").find("one JSON object per line"), std::string::npos);
  EXPECT_NE(refusal(R"({"images": "/p"})").find("lacks \"state\""), std::string::npos);
  EXPECT_NE(refusal(R"({"state": "/s"})").find("lacks \"images\""), std::string::npos);
  EXPECT_NE(refusal(R"({"images": "/p", "state": "/s", "step": 3})").find("\"step\""),
            std::string::npos);
  EXPECT_NE(refusal(R"({"images": "/p", "state": "/s", "instructions": "go"})")
                .find("unknown request key \"instructions\""),
            std::string::npos);
  EXPECT_NE(refusal("\"\xff\xfe\"").find("one JSON object"), std::string::npos);  // not UTF-8
}

TEST(StepRequest, AnErrorReplyIsJsonWhateverItQuotes) {
  // The refusal quotes the line; a line cut inside a UTF-8 sequence, or not UTF-8 at all, must
  // still give a reply the robot can parse.
  const std::string cut = std::string(79, 'x') + "\xc3\xa9 rest";  // 'é' across byte 80
  for (const std::string& line : {cut, std::string("\xff{\"images\"")}) {
    const auto reply = nlohmann::json::parse(stepErrorReply(refusal(line), 2));
    EXPECT_EQ(reply.at("exit_code"), 2);
    EXPECT_NE(reply.at("error").get<std::string>().find("\xef\xbf\xbd"), std::string::npos)
        << "U+FFFD in place of the stray bytes";
  }
  const auto plain = nlohmann::json::parse(stepErrorReply("LLM unreachable", 1));
  EXPECT_EQ(plain.at("error"), "LLM unreachable");
  EXPECT_EQ(plain.at("exit_code"), 1);
}

}  // namespace
}  // namespace smartway::runs
