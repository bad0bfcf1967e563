#include "mllm/prompt.h"

#include <gtest/gtest.h>

#include "core/errors.h"
#include "core/geometry.h"
#include "testing/support.h"

namespace smartway::mllm {
namespace {
using namespace smartway::nav;

double deg(double d) { return core::degToRad(d); }

TEST(Prompt, MultiScaleTurnPhrases) {
  EXPECT_EQ(turnPhrase(deg(0)), "go forward");
  EXPECT_EQ(turnPhrase(deg(-14)), "go forward");
  EXPECT_EQ(turnPhrase(deg(-30)), "turn slight left");
  EXPECT_EQ(turnPhrase(deg(30)), "turn slight right");
  EXPECT_EQ(turnPhrase(deg(60)), "turn right");
  EXPECT_EQ(turnPhrase(deg(-90)), "turn sharp left");
  EXPECT_EQ(turnPhrase(deg(140)), "turn sharp right");
  EXPECT_EQ(turnPhrase(deg(180)), "turn around");
  EXPECT_EQ(turnPhrase(deg(-170)), "turn around");
  EXPECT_EQ(turnPhrase(deg(350)), "go forward");  // wrapped
}

Observation fixedStep() {
  Observation o;
  o.step = 1;
  o.instruction = "Walk past the sofa and stop at the fridge.";
  Candidate a;
  a.bearing_rad = deg(-30);
  a.distance_m = 1.5;
  a.tags = {"sofa", "lamp"};
  Candidate b;
  b.bearing_rad = deg(90);
  b.distance_m = 2.25;
  o.candidates = {a, b};
  HistoryEntry h;
  o.history = {h};
  return o;
}

TEST(Prompt, GoldenStepPromptAndMessageJson) {
  const auto t = PromptTemplates::load("configs/prompts/plus");
  const auto o = fixedStep();
  const auto options = actionOptions(o, BacktrackMode::kLast);
  ASSERT_EQ(options.size(), 4u);
  const auto p =
      buildStepPrompt(t, o, "1. pass the sofa 2. stop at the fridge",
                      {"Step 1: go forward (0 deg), 2.00 m; arrived where you see: sofa, table"},
                      options, {{'j', 'p', 'g'}, {}}, "image/jpeg", 20);
  const std::string user_text =
      "Instruction: Walk past the sofa and stop at the fridge.\n\n"
      "Previous Planning:\n1. pass the sofa 2. stop at the fridge\n\n"
      "History:\nStep 1: go forward (0 deg), 2.00 m; arrived where you see: sofa, table\n\n"
      "Action options (step 2):\n"
      "A. turn slight left (30 deg), 1.50 m; objects: sofa, lamp\n"
      "[image: A]\n"
      "B. turn sharp right (90 deg), 2.25 m\n"
      "C. Stop\n"
      "D. Move back to last position in an opposite direction\n\n"
      "Choose one of A, B, C, D. Reply in JSON: {\"thought\": \"...\", \"new_planning\": \"...\", "
      "\"action\": \"<letter>\"}\n";
  EXPECT_EQ(p.text, t.system + "\n\n" + user_text);
  EXPECT_EQ(p.image_letters, std::vector<char>{'A'});
  llm::RequestOptions ro;
  ro.structured_output = false;
  const std::string body = llm::requestBody(p.request, ro);
  const std::string expected_user =
      R"({"role":"user","content":[{"type":"text","text":"Instruction: Walk past the sofa and stop at the fridge.\n\n)"
      R"(Previous Planning:\n1. pass the sofa 2. stop at the fridge\n\nHistory:\nStep 1: go forward (0 deg), 2.00 m; )"
      R"(arrived where you see: sofa, table\n\nAction options (step 2):\nA. turn slight left (30 deg), 1.50 m; objects: sofa, lamp\n"},)"
      R"({"type":"image_url","image_url":{"url":"data:image/jpeg;base64,anBn","detail":"low"}},)"
      R"({"type":"text","text":"B. turn sharp right (90 deg), 2.25 m\nC. Stop\nD. Move back to last position in an opposite direction\n\n)"
      R"(Choose one of A, B, C, D. Reply in JSON: {\"thought\": \"...\", \"new_planning\": \"...\", \"action\": \"<letter>\"}\n"}]})";
  EXPECT_NE(body.find(expected_user), std::string::npos) << body;
  EXPECT_EQ(
      body.rfind(
          R"({"model":"gpt-4o-2024-08-06","messages":[{"role":"system","content":"You are an embodied robot)",
          0),
      0u);
}

TEST(Prompt, BacktrackModesAndTheImageCap) {
  auto o = fixedStep();
  EXPECT_EQ(actionOptions(o, BacktrackMode::kOff).size(), 3u);  // no "move back"
  o.history.resize(3);
  const auto any = actionOptions(o, BacktrackMode::kAny);
  ASSERT_EQ(any.size(), 6u);  // 2 moves, stop, last, places 2 and 1
  EXPECT_EQ(any[3].history_index, 2);
  EXPECT_EQ(any[5].text, "Move back to place 1 (where step 1 began)");
  o.history.clear();
  EXPECT_EQ(actionOptions(o, BacktrackMode::kLast).size(), 3u);  // nowhere to go back to yet
  const auto t = PromptTemplates::load("configs/prompts/plus");
  const auto p = buildStepPrompt(t, o, "", {}, actionOptions(o, BacktrackMode::kLast), {{1}, {2}},
                                 "image/jpeg", 1);
  EXPECT_EQ(p.image_letters, std::vector<char>{'A'});  // the nearer-ahead candidate keeps its image
  EXPECT_NE(p.text.find("(none: this is the first step)"), std::string::npos);
  EXPECT_NE(p.text.find("(none yet)"), std::string::npos);
}

TEST(Prompt, TemplatesWithAMissingFileOrPlaceholderAreRefused) {
  smartway::testing::TempDir dir;
  smartway::testing::writeText(dir / "system.txt", "sys");
  smartway::testing::writeText(dir / "retry.txt", "{{error}}");
  EXPECT_THROW(PromptTemplates::load(dir.path()), core::InputError);  // step.txt missing
  smartway::testing::writeText(dir / "step.txt", "{{instruction}} without options");
  EXPECT_THROW(PromptTemplates::load(dir.path()), core::InputError);
  smartway::testing::writeText(dir / "step.txt", "{{instruction}} {{options}} {{mood}}");
  try {
    PromptTemplates::load(dir.path());
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("{{mood}}"), std::string::npos) << e.what();
  }
  smartway::testing::writeText(dir / "step.txt", "{{options}}");
  EXPECT_NO_THROW(PromptTemplates::load(dir.path()));
}

TEST(Prompt, AnInstructionCannotInjectThePlaceholder) {
  auto o = fixedStep();
  o.instruction = "go {{options}} now";
  const auto t = PromptTemplates::load("configs/prompts/plus");
  const auto p =
      buildStepPrompt(t, o, "", {}, actionOptions(o, BacktrackMode::kLast), {}, "image/jpeg", 0);
  EXPECT_NE(p.text.find("Instruction: go {{options}} now"), std::string::npos);
  EXPECT_NE(p.text.find("A. turn slight left"), std::string::npos);
}

}  // namespace
}  // namespace smartway::mllm
