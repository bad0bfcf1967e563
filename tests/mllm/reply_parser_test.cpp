#include "mllm/reply_parser.h"

#include <gtest/gtest.h>

namespace smartway::mllm {
namespace {

const std::vector<std::string> kOptions = {"turn slight left (30 deg), 1.50 m; objects: sofa, lamp",
                                           "go forward (0 deg), 2.25 m; objects: table",
                                           "turn around (180 deg), 1.00 m", "Stop",
                                           "Move back to last position in an opposite direction"};

struct Case {
  const char* reply;
  int option;  // -1: unusable
};

// Replies as GPT-4o, Qwen2-VL, LLaVA and llama.cpp servers really phrase them.
const Case kCases[] = {
    {R"({"thought": "The sofa is on the left.", "new_planning": "pass the sofa, find the fridge", "action": "A"})",
     0},
    {"```json\n{\"thought\": \"ahead is the table\", \"new_planning\": \"go on\", \"action\": "
     "\"B\"}\n```",
     1},
    {"```\n{\"Thought\": \"x\", \"New Planning\": \"y\", \"Action\": \"(C)\"}\n```", 2},
    {"Sure! Here is my answer:\n{\"thought\": \"done\", \"new_planning\": \"\", \"action\": "
     "\"D\"}\nHope this helps.",
     3},
    {R"({"thought": "wrong room", "new_planning": "go back", "action": "E. Move back to last position in an opposite direction"})",
     4},
    {R"({"thought": "t", "new_planning": "p", "action": "b"})", 1},
    {R"({"thought": "t", "new_planning": "p", "action": "Stop"})", 3},
    {R"({"thought": "t", "action": "Option A"})", 0},
    {"Thought: The instruction says to pass the sofa.\nNew Planning: 1. pass sofa 2. "
     "fridge\nAction: A",
     0},
    {"Thought: I see the table.\nNew Planning: reach the table\nAction: (B)", 1},
    {"**Thought:** the fridge is behind me\n**New Planning:** turn around\n**Action:** C", 2},
    {"Thought: x\nNew Planning: y\nAction: c) turn around", 2},
    {"thought: x\nnew planning: y\naction: d", 3},
    {"Thought: I have arrived.\nAction: Stop\nI am confident the goal is reached.", 3},
    {"Thought: this is a dead end.\nAction: Move back to last position in an opposite direction",
     4},
    {"Thought: going ahead.\nAction: go forward (0 deg), 2.25 m; objects: table", 1},
    {"Thought: going ahead.\nAction: Option B.", 1},
    {"I think the best option is (B) because the table is ahead.", 1},
    {"The sofa is on the left (A), the table ahead (B); I choose (A).", 0},
    {"B", 1},
    {"  e  ", 4},
    {"Action: **A**", 0},
    {"Thought: hmm\nAction: A.\n\nExplanation: the sofa is to the left, as required.", 0},
    // Unusable: re-asked.
    {"", -1},
    {"I am not sure where to go.", -1},
    {R"({"thought": "t", "new_planning": "p", "action": "Z"})", -1},
    {"Thought: x\nAction: H", -1},
    {R"({"thought": "no action key"})", -1},
    {"Action: fly to the moon", -1},
};

TEST(ReplyParser, RealLookingReplies) {
  for (const auto& c : kCases) {
    const auto r = parseReply(c.reply, kOptions);
    EXPECT_EQ(r.option, c.option) << "reply: " << c.reply << "\nerror: " << r.error
                                  << " how: " << r.how;
    EXPECT_EQ(r.ok, c.option >= 0) << c.reply;
    if (!r.ok) {
      EXPECT_FALSE(r.error.empty()) << c.reply;
    }
  }
  EXPECT_GE(std::size(kCases), 20u);
}

TEST(ReplyParser, KeepsThoughtAndPlan) {
  auto r = parseReply(
      R"({"thought": "sofa left", "new_planning": "1. sofa 2. fridge", "action": "A"})", kOptions);
  EXPECT_EQ(r.thought, "sofa left");
  EXPECT_EQ(r.plan, "1. sofa 2. fridge");
  EXPECT_EQ(r.how, "json");
  r = parseReply("Thought: the sofa is left\nNew Planning: 1. sofa\n2. fridge\nAction: A",
                 kOptions);
  EXPECT_EQ(r.thought, "the sofa is left");
  EXPECT_EQ(r.plan, "1. sofa\n2. fridge");
  EXPECT_EQ(r.how, "action_line");
}

TEST(ReplyParser, ALoneSurrogateEscapeLeavesTheJsonReadable) {
  const auto r = parseReply(R"({"thought": "sofa \ud83d", "action": "C"})", kOptions);
  EXPECT_EQ(r.how, "json");
  EXPECT_EQ(r.option, 2);
  EXPECT_EQ(r.thought, "sofa \xEF\xBF\xBD");
}

TEST(ReplyParser, ErrorsSayWhatToAnswer) {
  auto r = parseReply(R"({"action": "Z"})", kOptions);
  EXPECT_NE(r.error.find("option Z does not exist"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("A-E"), std::string::npos) << r.error;
  r = parseReply("no idea", kOptions);
  EXPECT_NE(r.error.find("Action: <letter>"), std::string::npos) << r.error;
}

TEST(ReplyParser, AmbiguousOptionTextIsNotGuessed) {
  const std::vector<std::string> two = {"turn left (60 deg), 1.00 m", "turn left (70 deg), 2.00 m",
                                        "Stop"};
  EXPECT_FALSE(parseReply("Action: turn left", two).ok);
  EXPECT_EQ(parseReply("Action: turn left (70 deg), 2.00 m", two).option, 1);
}

}  // namespace
}  // namespace smartway::mllm
