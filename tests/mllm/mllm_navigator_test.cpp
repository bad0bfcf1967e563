#include "mllm/mllm_navigator.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/config.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/json_io.h"
#include "nav/fixture.h"
#include "llm/client.h"
#include "nav/runner.h"
#include "runs/navigators.h"
#include "runs/vln_evaluation.h"
#include "testing/llm_server.h"

namespace smartway::mllm {
namespace {
namespace fs = std::filesystem;
using namespace smartway::nav;
using namespace smartway::runs;
using smartway::testing::chatReply;
using smartway::testing::LlmTestServer;
using smartway::testing::ScriptedReply;

llm::ClientConfig clientConfig(const LlmTestServer& server, const fs::path& cache,
                               llm::CacheMode mode = llm::CacheMode::kOff) {
  llm::ClientConfig c;
  c.base_url = server.baseUrl();
  c.api_key_env = "";
  c.retry_base_s = 0.01;
  c.max_retries = 1;
  c.timeout_s = 10;
  c.cache = mode;
  c.cache_file = cache.string();
  return c;
}

NavigatorConfig mllmConfig();

// The tagger a run would make for mllmConfig() (runs/navigators.h makes it once per run).
const Tagger& testTagger() {
  static const std::unique_ptr<Tagger> tagger = makeTagger(mllmConfig().tagger);
  return *tagger;
}

RunnerConfig smallRunner() {
  RunnerConfig c;
  c.tagger = &testTagger();
  c.candidates = CandidateSource::kUniform;  // five candidates at every pose, no model needed
  c.rig.rgb = {48, 48, 90};
  c.max_navigator_steps = 6;
  return c;
}

NavigatorConfig mllmConfig() {
  auto c = NavigatorConfig::ofType(NavigatorType::kMllm);
  c.tagger.image_px = 32;
  return c;
}

std::shared_ptr<const SceneAssets> sceneOf(const Episode& e) {
  SceneCacheOptions so;
  so.scenes_dir = fixture::world().scenes();
  return loadSceneAssets(e.scene_id, so);
}

std::string userTextOf(const std::string& body) {
  std::string out;
  const auto request =
      nlohmann::json::parse(body);  // a temporary's member would dangle in the loop
  for (const auto& m : request.at("messages")) {
    if (m.at("content").is_string())
      out += m.at("content").get<std::string>();
    else
      for (const auto& p : m.at("content"))
        if (p.at("type") == "text") out += p.at("text").get<std::string>();
  }
  return out;
}

TEST(MllmNavigator, AFullEpisodeWithABacktrackReturnsToTheEarlierViewpoint) {
  const auto& e = fixture::world().episodes.front();
  const auto scene = sceneOf(e);
  smartway::testing::TempDir dir;
  LlmTestServer server(
      {chatReply(
           R"({"thought": "the sofa is ahead", "new_planning": "1. reach the sofa 2. find the fridge", "action": "A"})",
           900, 40),
       chatReply("Thought: this looks wrong.\nNew Planning: go back and try the other way\n"
                 "Action: Move back to last position in an opposite direction",
                 950, 30),
       chatReply("```json\n{\"thought\": \"here\", \"new_planning\": \"done\", \"action\": "
                 "\"Stop\"}\n```",
                 1000, 20)});
  auto client = std::make_shared<llm::Client>(clientConfig(server, dir / "cache.sqlite"));
  NavigatorContext ctx{client, dir / "traces"};
  auto nav = navigators().make(mllmConfig(), ctx);
  const auto r = runEpisode(e, *scene, nullptr, *nav, smallRunner());

  ASSERT_EQ(r.steps.size(), 3u);
  EXPECT_EQ(r.steps[0].decision.kind, Decision::Kind::kMove);
  EXPECT_EQ(r.steps[0].decision.candidate, 0);
  ASSERT_EQ(r.steps[1].decision.kind, Decision::Kind::kBacktrack);
  EXPECT_EQ(r.steps[2].decision.kind, Decision::Kind::kStop);
  EXPECT_TRUE(r.stop_called);
  // Back where step 0 began, facing away from where the agent was.
  EXPECT_LT((r.steps[2].position - r.steps[0].position).horizontalNorm(), 0.3);
  const core::Vec3 away = r.steps[0].position - r.steps[1].position;
  EXPECT_LT(std::abs(core::bearingOfVector(r.steps[2].yaw, away)), core::degToRad(2));

  const auto bodies = server.bodies();
  ASSERT_EQ(bodies.size(), 3u);
  const std::string second = userTextOf(bodies[1]), third = userTextOf(bodies[2]);
  EXPECT_NE(second.find("Previous Planning:\n1. reach the sofa 2. find the fridge"),
            std::string::npos)
      << second;
  EXPECT_NE(second.find("Step 1: " + turnPhrase(r.steps[0].candidates[0].bearing_rad)),
            std::string::npos)
      << second;
  EXPECT_NE(second.find("; arrived where you see: "), std::string::npos) << second;
  EXPECT_NE(second.find("Move back to last position in an opposite direction"), std::string::npos);
  EXPECT_NE(third.find("Step 2: Move back to last position in an opposite direction; arrived"),
            std::string::npos)
      << third;
  EXPECT_NE(bodies[0].find("data:image/jpeg;base64,"), std::string::npos);  // candidate images sent
  EXPECT_NE(bodies[0].find("\"response_format\""), std::string::npos);

  const auto s = r.navigator;
  EXPECT_EQ(s.llm_calls, 3);
  EXPECT_EQ(s.backtracks, 1);
  EXPECT_EQ(s.prompt_tokens, 900 + 950 + 1000);
  EXPECT_EQ(s.completion_tokens, 90);
  EXPECT_NEAR(s.cost_usd, (2850 * 2.5 + 90 * 10.0) / 1e6, 1e-12);

  // The trace: one line per step with the prompt, images, raw reply and parsed action.
  std::ifstream in(dir / "traces" / (episodeFileName(e.id) + ".jsonl"));
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1].at("action").at("kind"), "backtrack");
  EXPECT_EQ(lines[1].at("action").at("how"), "option_text");
  EXPECT_NE(lines[0].at("prompt").get<std::string>().find("Instruction: " + e.instruction),
            std::string::npos);
  EXPECT_EQ(lines[0].at("replies").at(0).at("prompt_tokens"), 900);
  ASSERT_FALSE(lines[0].at("images").empty());
  EXPECT_TRUE(fs::exists(dir / "traces" / lines[0].at("images").at(0).get<std::string>()));
}

TEST(MllmNavigator, AnUnusableReplyIsReaskedThenFallsBack) {
  const auto& e = fixture::world().episodes.front();
  const auto scene = sceneOf(e);
  smartway::testing::TempDir dir;
  LlmTestServer server({chatReply("I am not sure."), chatReply("Action: Stop"), chatReply("hmm"),
                        chatReply("still no idea")});
  auto client = std::make_shared<llm::Client>(clientConfig(server, dir / "c.sqlite"));
  auto cfg = mllmConfig();
  cfg.images = false;
  auto nav = navigators().make(cfg, {client, {}});
  auto r = runEpisode(e, *scene, nullptr, *nav, smallRunner());
  EXPECT_EQ(r.steps.size(), 1u);
  EXPECT_EQ(r.navigator.reasks, 1);
  EXPECT_EQ(r.navigator.fallbacks, 0);
  const auto bodies = server.bodies();
  ASSERT_EQ(bodies.size(), 2u);
  EXPECT_EQ(bodies[0].find("image_url"), std::string::npos);  // images: false
  const auto retry = nlohmann::json::parse(bodies[1]).at("messages");
  ASSERT_EQ(retry.size(), 4u);  // system, user, the unusable reply, the correction
  EXPECT_EQ(retry[2].at("content"), "I am not sure.");
  EXPECT_NE(retry[3].at("content").get<std::string>().find("could not be used"), std::string::npos);

  cfg.fallback = Fallback::kForward;  // both replies unusable: the forward-most candidate
  auto forward = navigators().make(cfg, {client, {}});
  auto rc = smallRunner();
  rc.max_navigator_steps = 1;
  r = runEpisode(e, *scene, nullptr, *forward, rc);
  EXPECT_EQ(r.navigator.fallbacks, 1);
  ASSERT_EQ(r.steps[0].decision.kind, Decision::Kind::kMove);
  for (const auto& c : r.steps[0].candidates)
    EXPECT_LE(
        std::abs(
            r.steps[0].candidates[static_cast<size_t>(r.steps[0].decision.candidate)].bearing_rad),
        std::abs(c.bearing_rad) + 1e-9);
}

TEST(MllmNavigator, StateRoundTripsAndBadStateIsRefused) {
  smartway::testing::TempDir dir;
  LlmTestServer server(
      {chatReply(R"({"thought": "t", "new_planning": "the plan", "action": "A"})")});
  auto client = std::make_shared<llm::Client>(clientConfig(server, dir / "c.sqlite"));
  MllmNavigator a(mllmConfig(), client);
  a.begin("ep");
  Observation o;
  o.instruction = "go";
  Candidate c;
  c.tags = {"sofa"};
  o.candidates = {c};
  EXPECT_EQ(a.decide(o).kind, Decision::Kind::kMove);
  MllmNavigator b(mllmConfig(), client);
  b.begin("ep");
  b.restoreState(a.saveState());
  EXPECT_EQ(b.plan(), "the plan");
  EXPECT_EQ(b.historyLines(), a.historyLines());
  EXPECT_EQ(b.episodeStats().llm_calls, 1);
  EXPECT_THROW(b.restoreState("{\"plan\": 3}"), core::InputError);
  EXPECT_THROW(b.restoreState("not json"), core::InputError);
}

VlnEvalConfig evalConfig(const LlmTestServer& server, const fs::path& cache, llm::CacheMode mode) {
  const auto& w = fixture::world();
  VlnEvalConfig c;
  c.episodes_file = w.dir / "val.json.gz";
  c.gt_file = w.dir / "val_gt.json.gz";
  c.scenes_dir = w.scenes();
  c.runner = smallRunner();
  c.runner.max_navigator_steps = 3;
  c.navigator = mllmConfig();
  c.llm = clientConfig(server, cache, mode);
  c.subset.limit = 3;
  c.workers = 2;
  c.vis_episodes = 0;
  return c;
}

// Always the first option, so the trajectory is a function of the prompts alone.
LlmTestServer::Handler firstOption() {
  return [](const std::string&, int) { return chatReply("Action: A", 500, 10); };
}

TEST(MllmNavigator, FailedEpisodesAreRecordedAndARerunResumesThem) {
  smartway::testing::TempDir dir;
  {
    LlmTestServer down({ScriptedReply(503, "<html>Service Unavailable</html>", "text/html")});
    const auto s = runVlnEvaluation(evalConfig(down, dir / "cache.sqlite", llm::CacheMode::kWrite),
                                    dir / "run");
    EXPECT_EQ(s.num_failed, 3);
    std::ifstream in(dir / "run" / "episodes.jsonl");
    for (std::string line; std::getline(in, line);) {
      const auto j = nlohmann::json::parse(line);
      EXPECT_EQ(j.at("error_kind"), "transient");
      EXPECT_NE(j.at("error").get<std::string>().find("503"), std::string::npos) << line;
    }
  }
  LlmTestServer up(firstOption());
  const auto s =
      runVlnEvaluation(evalConfig(up, dir / "cache.sqlite", llm::CacheMode::kWrite), dir / "run");
  EXPECT_EQ(s.num_failed, 0);
  EXPECT_EQ(s.ran_now, 3);
  EXPECT_EQ(s.metrics.num_episodes, 3);
  const auto m = core::readJson(dir / "run" / "metrics.json");
  EXPECT_EQ(m.at("llm").at("prompt_tokens").get<int64_t>(), 500 * up.requestCount());
  EXPECT_EQ(m.at("navigator_stats").at("llm_calls").get<int64_t>(), up.requestCount());
  EXPECT_TRUE(fs::exists(dir / "run" / "traces"));
}

TEST(MllmNavigator, ACachedRunReplaysTheSameTrajectoriesWithoutTheServer) {
  smartway::testing::TempDir dir;
  VlnEvalSummary first;
  {
    LlmTestServer up(firstOption());
    first =
        runVlnEvaluation(evalConfig(up, dir / "cache.sqlite", llm::CacheMode::kWrite), dir / "a");
  }
  LlmTestServer gone({ScriptedReply(500, "should not be called")});
  const auto replay =
      runVlnEvaluation(evalConfig(gone, dir / "cache.sqlite", llm::CacheMode::kRead), dir / "b");
  EXPECT_EQ(gone.requestCount(), 0);
  EXPECT_EQ(replay.num_failed, 0);
  EXPECT_DOUBLE_EQ(replay.metrics.tl, first.metrics.tl);
  EXPECT_DOUBLE_EQ(replay.metrics.ne, first.metrics.ne);
  EXPECT_EQ(replay.navigator.cost_usd, 0);  // replayed for free
  EXPECT_EQ(replay.navigator.cache_hits, replay.navigator.llm_calls);
}

TEST(MllmNavigator, ARefusedKeyStopsTheRunWithABadInputError) {
  smartway::testing::TempDir dir;
  LlmTestServer refusing(
      {ScriptedReply(401, R"({"error":{"message":"Incorrect API key provided"}})")});
  auto c = evalConfig(refusing, dir / "cache.sqlite", llm::CacheMode::kOff);
  c.workers = 1;
  try {
    runVlnEvaluation(c, dir / "run");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("Incorrect API key"), std::string::npos) << e.what();
  }
  EXPECT_EQ(refusing.requestCount(), 1);  // neither retried nor tried on the other episodes
  std::ifstream in(dir / "run" / "episodes.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(nlohmann::json::parse(line).at("error_kind"), "fatal");
}

}  // namespace
}  // namespace smartway::mllm

namespace smartway::mllm {
namespace {
// A smartway run (protocol and style) through eval_vln's runner against a loopback server:
// every request has upstream's shape, stop is absent from the first two requests of every
// episode and option A from the third, and success implies STOP in every record.
TEST(MllmNavigator, SmartwayRunSendsUpstreamShapedRequests) {
  const auto& w = fixture::world();
  smartway::testing::TempDir dir;
  // Step 0: B, step 1: the last option (a backtrack when offered), step 2 on: a reply that is not
  // JSON (upstream's index 0: STOP).
  LlmTestServer server([](const std::string& body, int) {
    const auto text =
        nlohmann::json::parse(body)["messages"][1]["content"].back()["text"].get<std::string>();
    if (text.find("Action options (step 0)") != std::string::npos)
      return chatReply(R"({"Thought": "t", "New Planning": "p", "Action": "B"})");
    if (text.find("Action options (step 1)") != std::string::npos) {
      const auto last = text.rfind("', '");
      const char letter = last == std::string::npos ? 'A' : text[last + 4];
      return chatReply(std::string(R"({"Thought": "t", "Action": ")") + letter + "\"}");
    }
    return chatReply("I would stop here.");
  });
  VlnEvalConfig c;
  c.episodes_file = w.dir / "val.json.gz";
  c.gt_file = w.dir / "val_gt.json.gz";
  c.scenes_dir = w.scenes();
  const auto cfg = core::Config::fromString(
      "vln: {protocol: smartway, candidates: uniform}\ncamera: {rgb: {width: 48, height: 48}}\n");
  c.runner = RunnerConfig::fromConfig(cfg.root().section("vln"), cfg.root());
  c.navigator = mllmConfig();
  c.navigator.style = PromptStyle::kSmartway;
  c.navigator.prompts = "configs/prompts/smartway";
  c.llm = clientConfig(server, dir / "cache.sqlite");
  c.subset.limit = 3;
  c.workers = 1;  // requests in episode order
  c.vis_episodes = 0;
  const auto s = runVlnEvaluation(c, dir / "run");
  EXPECT_EQ(s.num_failed, 0);
  const auto bodies = server.bodies();
  ASSERT_EQ(bodies.size(), 9u);  // three decisions per episode
  int t = -1;
  for (const auto& b : bodies) {
    const auto j = nlohmann::json::parse(b);
    const auto text = j["messages"][1]["content"].back()["text"].get<std::string>();
    t = text.find("Action options (step 0)") != std::string::npos ? 0 : t + 1;
    EXPECT_NE(text.find("Action options (step " + std::to_string(t) + "): ['A. "),
              std::string::npos)
        << text;
    EXPECT_EQ(text.find("'A. stop'") != std::string::npos, t >= 2) << text;
    EXPECT_EQ(j["response_format"], nlohmann::json({{"type", "json_object"}}));
    EXPECT_EQ(j["max_tokens"], 600);
    EXPECT_TRUE(j["messages"][0]["content"].is_string());
    const auto& parts = j["messages"][1]["content"];
    for (size_t k = 0; k + 1 < parts.size(); k += 2) {
      EXPECT_EQ(parts[k]["text"].get<std::string>().rfind("Image ", 0), 0u);
      EXPECT_EQ(parts[k + 1]["type"], "image_url");
      EXPECT_EQ(parts[k + 1]["image_url"]["detail"], "low");
    }
  }
  // Every body equals what the golden-tested builder (tests/mllm/smartway_prompt_test.cpp) makes
  // from that step's inputs as the run recorded them: candidates, tags, the JPEGs in the traces.
  const auto episodes = loadEpisodes(c.episodes_file, c.gt_file);
  std::ifstream in(dir / "run" / "episodes.jsonl");
  int records = 0;
  size_t body = 0;
  for (std::string line; std::getline(in, line); ++records) {
    const auto j = nlohmann::json::parse(line);
    if (j["metrics"]["success"].get<bool>()) {
      EXPECT_TRUE(j["stop_called"].get<bool>()) << line;
    }
    EXPECT_EQ(j["steps"][1]["action"], "reverse");  // offered at step 1 and taken
    EXPECT_EQ(j["path_distance"].size(), j["path"].size());
    const auto id = j["episode_id"].get<std::string>();
    const auto episode = std::find_if(episodes.begin(), episodes.end(),
                                      [&](const Episode& e) { return e.id == id; });
    ASSERT_NE(episode, episodes.end());
    SmartwayDialogue dialogue(SmartwayPhrases::load("configs/prompts/smartway"));
    std::ifstream trace(dir / "run" / "traces" / (episodeFileName(id) + ".jsonl"));
    double last_move = 0;
    int t = 0;
    for (std::string tl; std::getline(trace, tl); ++t, ++body) {
      const auto tj = nlohmann::json::parse(tl);
      const auto& rec = j["steps"][static_cast<size_t>(t)];
      Observation o;
      o.step = t;
      o.instruction = episode->instruction;
      o.stop_allowed = t >= 2;
      for (const auto& cj : rec["candidates"]) {
        Candidate cand;
        cand.bearing_rad = core::degToRad(cj["bearing_deg"].get<double>());
        cand.distance_m = cj["distance_m"].get<double>();
        cand.tags = cj["tags"].get<std::vector<std::string>>();
        o.candidates.push_back(cand);
      }
      const auto order = dialogue.build(o, true, last_move, {}, "image/jpeg").order;
      std::vector<std::vector<uint8_t>> images(o.candidates.size());
      for (size_t k = 0; k < tj["images"].size(); ++k) {
        const std::string bytes =
            core::readFile(dir / "run" / "traces" / tj["images"][k].get<std::string>());
        images[static_cast<size_t>(order[k])] = std::vector<uint8_t>(bytes.begin(), bytes.end());
      }
      const auto step = dialogue.build(o, true, last_move, images, "image/jpeg");
      ASSERT_LT(body, bodies.size());
      EXPECT_EQ(llm::requestBody(step.request, c.llm.requestOptions()), bodies[body])
          << id << " step " << t;
      dialogue.read(step, tj["replies"][0]["text"].get<std::string>());
      if (rec["action"] == "move")
        last_move = o.candidates[rec["candidate"].get<size_t>()].distance_m;
    }
  }
  EXPECT_EQ(records, 3);
  EXPECT_EQ(body, bodies.size());
  const auto metrics = core::readJson(dir / "run" / "metrics.json");
  EXPECT_EQ(metrics["metric_rules"]["rule_set"], "smartway");
  EXPECT_EQ(metrics["dtw"], "fastdtw");
  EXPECT_EQ(metrics["navigator_style"], "smartway");
}
}  // namespace
}  // namespace smartway::mllm
