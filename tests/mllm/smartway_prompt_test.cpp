#include "mllm/smartway_prompt.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <sstream>
#include <random>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/json_io.h"
#include "llm/chat.h"
#include "testing/support.h"

namespace smartway::mllm {
namespace {
using namespace smartway::nav;
namespace fs = std::filesystem;

const SmartwayPhrases& phrases() {
  static const SmartwayPhrases p = SmartwayPhrases::load("configs/prompts/smartway");
  return p;
}

Candidate cand(int row, int column, std::vector<std::string> tags) {
  Candidate c;
  c.bearing_rad = core::degToRad(3.0 * row);
  c.distance_m = 0.25 * (column + 1);
  c.tags = std::move(tags);
  return c;
}

// get_action_concept_backtrack on upstream's float32 angles: row 10 (30 deg right) is still
// "forward" and row 110 (30 deg left) too, row 50 is "sharp right", not "around".
TEST(SmartwayPrompt, TurnWordsOnUpstreamAngles) {
  const auto& p = phrases();
  auto turn = [&](int row) { return smartwayTurn(p, core::degToRad(3.0 * row)); };
  const std::vector<std::pair<int, std::string>> boundaries{
      {0, "go forward"},         {10, "go forward"},       {11, "turn slight right"},
      {30, "turn slight right"}, {31, "turn sharp right"}, {50, "turn sharp right"},
      {51, "turn around"},       {70, "turn around"},      {71, "turn sharp left"},
      {90, "turn sharp left"},   {91, "turn slight left"}, {109, "turn slight left"},
      {110, "go forward"}};
  for (const auto& [row, word] : boundaries) EXPECT_EQ(turn(row), word) << row;
  EXPECT_EQ(smartwayTurn(p, core::kPi), "turn around");
  // The float32 angles themselves, against torch (the same 1.13 as upstream's environment).
  smartway::testing::TempDir dir;
  const auto r =
      smartway::testing::runCommand(smartway::testing::python() +
                                    " -c \"import torch, math, json; a = torch.arange(120); "
                                    "print(json.dumps([math.degrees(x) for x in (2*math.pi - "
                                    "a.float()/120*2*math.pi).tolist()]))\" > " +
                                    (dir / "angles.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto want = core::readJson(dir / "angles.json");
  for (int row = 0; row < 120; ++row)
    EXPECT_EQ(upstreamCounterClockwiseDeg(core::degToRad(3.0 * row)),
              want[static_cast<size_t>(row)].get<double>())
        << row;
}

TEST(SmartwayPrompt, TemplatesAreCheckedAtLoad) {
  smartway::testing::TempDir dir;
  for (const char* f : {"system.txt", "step.txt", "phrases.txt"})
    fs::copy_file(fs::path("configs/prompts/smartway") / f, dir / f);
  EXPECT_NO_THROW(SmartwayPhrases::load(dir.path()));
  const std::string good = core::readFile(dir / "phrases.txt");
  core::writeFileAtomic(dir / "phrases.txt", good + "bogus: x\n");
  EXPECT_THROW(SmartwayPhrases::load(dir.path()), core::InputError);
  core::writeFileAtomic(dir / "phrases.txt", good.substr(0, good.find("stop:")));
  EXPECT_THROW(SmartwayPhrases::load(dir.path()), core::InputError);
  core::writeFileAtomic(dir / "phrases.txt", good);
  core::writeFileAtomic(dir / "step.txt", "{{instruction}} {{nope}}");
  EXPECT_THROW(SmartwayPhrases::load(dir.path()), core::InputError);
  fs::remove(dir / "step.txt");
  EXPECT_THROW(SmartwayPhrases::load(dir.path()), core::InputError);
}

// The golden episode: fixed candidates (angles, distances, tags, stand-in image bytes) and
// replies; the request bodies of steps 0, 1, 2 and 5 byte for byte. Step 1 backtracks, so step 2
// offers no backtrack; stop is option A from step 2. SMARTWAY_UPDATE_GOLDEN=1 rewrites the files.
TEST(SmartwayPrompt, GoldenRequests) {
  SmartwayDialogue dialogue(phrases());
  const std::vector<std::vector<Candidate>> steps{
      {cand(95, 7, {"sofa", "lamp"}), cand(0, 3, {"door"}), cand(40, 11, {})},
      {cand(112, 4, {"fridge", "it's"}), cand(8, 9, {"sink"})},
      {cand(3, 5, {"table"}), cand(60, 2, {"chair", "rug"}), cand(4, 1, {"plant"})},
      {cand(20, 6, {"bed"})},
      {cand(100, 8, {"window"}), cand(30, 3, {"shelf"})},
      {cand(57, 10, {"oven", "fridge"}), cand(1, 0, {})},
  };
  const std::vector<std::string> replies{
      R"({"Thought": "The sofa is left.", "New Planning": "1. pass the sofa 2. find the fridge", "Action": "C"})",
      R"({"Thought": "Wrong way.", "New Planning": "go back", "Action": "C"})",
      R"({"Thought": "t", "New Planning": {"steps": ["kitchen"]}, "Action": "B"})",
      R"({"Thought": "t", "Action": "B"})",
      R"({"Thought": "t", "New Planning": "p4", "Action": "C"})",
  };
  llm::RequestOptions options;  // gpt-4o-2024-08-06, temperature 0, detail low
  std::vector<HistoryEntry> history;
  double last_move = 0;
  for (size_t t = 0; t < steps.size(); ++t) {
    Observation o;
    o.step = static_cast<int>(t);
    o.instruction = "Walk past the sofa, turn left and stop at the fridge.";
    o.candidates = steps[t];
    std::vector<std::vector<uint8_t>> images;
    for (size_t i = 0; i < o.candidates.size(); ++i)
      images.push_back({uint8_t(0xff), uint8_t(0xd8), uint8_t(t), uint8_t(i)});
    const auto step = dialogue.build(o, true, last_move, images, "image/jpeg");
    if (t == 0 || t == 1 || t == 2 || t == 5) {
      const std::string body = llm::requestBody(step.request, options);
      const fs::path golden =
          fs::path("tests/mllm/golden") / ("smartway_step" + std::to_string(t) + ".json");
      if (std::getenv("SMARTWAY_UPDATE_GOLDEN")) core::writeFileAtomic(golden, body + "\n");
      EXPECT_EQ(body + "\n", core::readFile(golden))
          << golden << " (SMARTWAY_UPDATE_GOLDEN=1 rewrites it)";
    }
    // Stop is absent before step 2 and option A from it.
    EXPECT_EQ(step.options.front() == "A. stop", t >= 2) << t;
    EXPECT_EQ(std::count(step.options.begin(), step.options.end(), "A. stop"), t >= 2 ? 1 : 0);
    // The backtrack option: not at t = 0, not right after a backtrack (step 2), else last.
    const bool backtrack = step.options.back().find(phrases().backtrack) != std::string::npos;
    EXPECT_EQ(backtrack, t != 0 && t != 2) << t;
    // Every image after its "Image k:" part, all before the text.
    const auto& parts = step.request.messages.at(1).content;
    ASSERT_EQ(parts.size(), 2 * o.candidates.size() + 1);
    EXPECT_EQ(parts.back().text, step.text);
    EXPECT_TRUE(step.request.json_object);
    EXPECT_EQ(step.request.max_tokens, 600);
    if (t >= replies.size()) break;
    const auto out = dialogue.read(step, replies[t]);
    EXPECT_TRUE(out.exact);
    if (out.decision.kind == Decision::Kind::kMove)
      last_move = o.candidates[static_cast<size_t>(out.decision.candidate)].distance_m;
  }
  // The history carries each chosen option's full text; the reverse is step 1.
  EXPECT_NE(dialogue.history().find("step 0: turn slight left towards Place 3"), std::string::npos)
      << dialogue.history();
  EXPECT_NE(dialogue.history().find(", step 1: " + phrases().backtrack), std::string::npos);
  EXPECT_EQ(dialogue.planning(), "p4");
}

// Upstream's index-0 rule: a reply that is not JSON, has no Action or names no letter takes the
// first option: the first candidate before step 2, STOP after.
TEST(SmartwayPrompt, UnusableRepliesTakeIndexZero) {
  for (const std::string& reply : {std::string("I think B."), std::string(R"({"Action": "b"})"),
                                   std::string(R"({"Action": 2})"), std::string(R"(["A"])"),
                                   std::string(R"({"Thought": "x"})")}) {
    for (int t : {0, 1, 2, 7}) {
      SmartwayDialogue d(phrases());
      Observation o;
      o.step = t;
      o.candidates = {cand(30, 2, {}), cand(3, 4, {})};
      const auto step = d.build(o, false, 0, {}, "image/jpeg");
      const auto out = d.read(step, reply);
      EXPECT_FALSE(out.exact) << reply;
      EXPECT_FALSE(out.note.empty());
      if (t < 2) {
        ASSERT_EQ(out.decision.kind, Decision::Kind::kMove) << reply << " " << t;
        EXPECT_EQ(out.decision.candidate, 1);  // row 1 comes before row 10 clockwise
      } else {
        EXPECT_EQ(out.decision.kind, Decision::Kind::kStop) << reply << " " << t;
      }
      EXPECT_EQ(d.planning(), phrases().no_plan);
    }
  }
}

// json.loads reads a reply with a lone surrogate escape (trainer:463), so upstream takes its
// Action: so does this, with U+FFFD for the surrogate in the plan it prints next.
TEST(SmartwayPrompt, ALoneSurrogateInTheReplyKeepsItsAction) {
  SmartwayDialogue d(phrases());
  Observation o;
  o.candidates = {cand(30, 2, {}), cand(3, 4, {})};
  const auto step = d.build(o, false, 0, {}, "image/jpeg");
  const auto out =
      d.read(step, R"({"Thought": "\ud83d", "New Planning": "go \udc00", "Action": "B"})");
  EXPECT_TRUE(out.exact) << out.note;
  ASSERT_EQ(out.decision.kind, Decision::Kind::kMove);
  EXPECT_EQ(out.decision.candidate, 0);  // B: row 30, after row 3 clockwise
  EXPECT_EQ(d.planning(), "go \xEF\xBF\xBD");
}

// The option, stop, history and index rules against a Python transcription of upstream's
// algorithm (tests/mllm/smartway_options_reference.py, our code following
// one_stage_prompt_manager.py) on 200 random steps: the same option lists, user texts, image
// labels, decisions and histories.
TEST(SmartwayPrompt, MatchesThePythonTranscriptionOnRandomSteps) {
  std::mt19937_64 rng(97);
  const std::vector<std::string> plans{R"("plan 1")",
                                       R"("it's the fridge")",
                                       R"(["pass the sofa", "stop at the fridge"])",
                                       R"({"done": ["hall"], "next": "kitchen"})",
                                       "2",
                                       "1.5e-05",
                                       "null",
                                       "true",
                                       "NaN",  // json.loads's own constants and big ints
                                       "[1e400, -Infinity]",
                                       "123456789012345678901234"};
  const std::vector<std::string> vocabulary{"sofa",       "chair", "it's",  "lamp",
                                            "say \"hi\"", "door",  "fridge"};
  nlohmann::json episodes = nlohmann::json::array();
  std::vector<nlohmann::json> got;
  int steps_total = 0;
  while (steps_total < 200) {
    SmartwayDialogue d(phrases());
    nlohmann::json episode{{"instruction", "Go to the kitchen, it's on the left."},
                           {"backtrack", rng() % 4 != 0},
                           {"steps", nlohmann::json::array()}};
    double last_move = 0;
    std::vector<nlohmann::json> outputs;
    for (int t = 0; t < 12 && steps_total < 200; ++t, ++steps_total) {
      Observation o;
      o.step = t;
      o.instruction = episode["instruction"];
      const int n = 1 + static_cast<int>(rng() % 5);
      nlohmann::json cands = nlohmann::json::array();
      for (int i = 0; i < n; ++i) {
        std::vector<std::string> tags;
        for (int k = static_cast<int>(rng() % 3); k > 0; --k)
          tags.push_back(vocabulary[rng() % vocabulary.size()]);
        const int row = static_cast<int>(rng() % 120), col = static_cast<int>(rng() % 12);
        o.candidates.push_back(cand(row, col, tags));
        cands.push_back({{"row", row}, {"col", col}, {"tags", tags}});
      }
      std::vector<std::vector<uint8_t>> images(o.candidates.size(), std::vector<uint8_t>{1});
      const auto step = d.build(o, episode["backtrack"], last_move, images, "image/jpeg");
      std::string reply;
      const int kind = static_cast<int>(rng() % 6);
      const char letter =
          static_cast<char>('A' + rng() % (step.options.size() + 1));  // sometimes one too far
      if (kind == 0)
        reply = "not json";
      else if (kind == 1)
        reply = R"({"Thought": "x", "Action": ")" + std::string(1, static_cast<char>(letter + 32)) +
                "\"}";
      else  // plans of every JSON type: PM:245 prints Python's str() of each
        reply = R"({"Thought": "x", "New Planning": )" + plans[rng() % plans.size()] +
                R"(, "Action": ")" + std::string(1, letter) + "\"}";
      const auto out = d.read(step, reply);
      episode["steps"].push_back({{"candidates", cands}, {"reply", reply}});
      got.push_back({{"options", step.options},
                     {"text", step.text},
                     {"image_places", step.image_places},
                     {"kind", decisionName(out.decision.kind)},
                     {"candidate", out.decision.candidate},
                     {"history", d.history()},
                     {"planning", d.planning()}});
      if (out.decision.kind == Decision::Kind::kStop) break;
      last_move = out.decision.kind == Decision::Kind::kMove
                      ? o.candidates[static_cast<size_t>(out.decision.candidate)].distance_m
                      : last_move;
    }
    episodes.push_back(episode);
  }
  smartway::testing::TempDir dir;
  core::writeJsonAtomic(dir / "in.json",
                        {{"episodes", episodes}, {"prompts", "configs/prompts/smartway"}});
  const auto r = smartway::testing::runCommand(
      smartway::testing::python() + " tests/mllm/smartway_options_reference.py " +
      (dir / "in.json").string() + " " + (dir / "out.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto want = core::readJson(dir / "out.json");
  ASSERT_EQ(want.size(), got.size());
  int stops = 0, reverses = 0, index0 = 0;
  for (size_t k = 0; k < got.size(); ++k) {
    for (const char* key :
         {"options", "text", "image_places", "kind", "candidate", "history", "planning"})
      EXPECT_EQ(got[k][key], want[k][key]) << "step " << k << " " << key;
    stops += got[k]["kind"] == "stop";
    reverses += got[k]["kind"] == "reverse";
    index0 += want[k]["index0"].get<bool>();
  }
  EXPECT_GT(stops, 5);  // every branch is exercised
  EXPECT_GT(reverses, 5);
  EXPECT_GT(index0, 20);
}

// scripts/import_prompts.py on a stand-in shaped like upstream's files: the folder it writes
// loads, and a request carries the stand-in's strings exactly.
TEST(SmartwayPrompt, ImportPromptsFromAnUpstreamShapedCheckout) {
  smartway::testing::TempDir dir;
  const auto r = smartway::testing::runCommand(
      smartway::testing::python() + " scripts/import_prompts.py tests/mllm/data/upstream_standin " +
      (dir / "prompts").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto p = SmartwayPhrases::load(dir / "prompts");
  EXPECT_EQ(p.system.substr(0, 64),
            "STANDIN role. STANDIN places with IDs. STANDIN images each step.");
  EXPECT_NE(
      p.system.find(
          "STANDIN history block.  \n        **STANDIN proof** line two.\nSTANDIN planning block."),
      std::string::npos);
  EXPECT_EQ(p.system.substr(p.system.size() - 24), "output: `\"Action\": \"A\"`.");
  EXPECT_EQ(p.stop, "STANDIN-stop");
  EXPECT_EQ(p.backtrack, "STANDIN back option");
  EXPECT_EQ(p.forward, "w-forward");
  EXPECT_EQ(p.slight_right, "w-slight-right");
  SmartwayDialogue d(p);
  Observation o;
  o.step = 2;
  o.instruction = "go";
  o.candidates = {cand(0, 3, {"door", "lamp"})};
  const auto step = d.build(o, true, 1.0, {{1}}, "image/jpeg");
  EXPECT_EQ(step.text,
            "Instruction: go\nHistory: \nPrevious Planning:\nSTANDIN first planning.\nAction "
            "options (step 2): "
            "['A. STANDIN-stop', 'B. w-forward STANDIN to 1 (Image 1) with door | lamp.', 'C. "
            "STANDIN back option']");
  EXPECT_EQ(step.request.messages[1].content[0].text, "Image 1:");
  // A checkout without the files is bad input.
  const auto bad =
      smartway::testing::runCommand(smartway::testing::python() + " scripts/import_prompts.py " +
                                    dir.path().string() + " " + (dir / "x").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
}

}  // namespace
}  // namespace smartway::mllm
