#include "eval/records.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "eval/metrics_json.h"

namespace smartway::eval {
namespace {
using nlohmann::json;

EpisodeRecord finishedRecord() {
  EpisodeRecord r;
  r.episode_id = "ep1";
  r.scene_id = "house_000001";
  r.instruction = "walk past the sofa";
  r.metrics.ne = 1.5;
  r.metrics.success = true;
  r.stop_called = true;
  r.actions = 12;
  r.path = {{0, 0, 0}, {0.25f, 0, 0}};
  r.path_distance = {2.0, 1.75};
  r.move_ends = {1};
  EpisodeStep step;
  step.position = {0, 0, 0};
  step.yaw = 0.5;
  step.candidates = {{30.0, 1.25, 0.75f, {"sofa", "lamp"}}};
  step.action = "backtrack";
  step.sub_steps = 4;
  step.seconds.render = 0.125;
  step.backtrack_to = EpisodeStep::Backtrack{0, {1, 0, 2}};
  r.steps = {step};
  r.navigator.llm_calls = 3;
  r.navigator.cost_usd = 0.01;
  r.seconds = 4.5;
  return r;
}

TEST(Records, AFinishedEpisodeRoundTripsWithTheKeysOfEpisodesJsonl) {
  const json j = finishedRecord();
  for (const char* key :
       {"episode_id", "scene_id", "instruction", "metrics", "stop_called", "actions", "path",
        "path_distance", "move_ends", "steps", "navigator", "seconds"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_FALSE(j.contains("error"));
  EXPECT_EQ(j["steps"][0]["candidates"][0]["bearing_deg"], 30.0);
  EXPECT_EQ(j["steps"][0]["backtrack_to"]["history_step"], 0);
  EXPECT_EQ(j["steps"][0]["seconds"]["render"], 0.125);
  EXPECT_EQ(j["metrics"]["NE"], 1.5);

  const auto back = j.get<EpisodeRecord>();
  EXPECT_EQ(json(back), j);
  EXPECT_FALSE(back.failed());
  ASSERT_EQ(back.steps.size(), 1u);
  ASSERT_TRUE(back.steps[0].backtrack_to.has_value());
  EXPECT_EQ(back.steps[0].backtrack_to->position, (core::Vec3{1, 0, 2}));
  EXPECT_EQ(back.navigator.llm_calls, 3);
}

TEST(Records, AFailedEpisodeHoldsOnlyItsError) {
  EpisodeRecord failed;
  failed.episode_id = "ep2";
  failed.scene_id = "house_000002";
  failed.error = "LLM: HTTP 500";
  failed.error_kind = "transient";
  const json j = failed;
  EXPECT_EQ(j, (json{{"episode_id", "ep2"},
                     {"scene_id", "house_000002"},
                     {"error", "LLM: HTTP 500"},
                     {"error_kind", "transient"}}));
  const auto back = j.get<EpisodeRecord>();
  EXPECT_TRUE(back.failed());
  ASSERT_TRUE(back.error_kind.has_value());
  EXPECT_EQ(*back.error_kind, "transient");
}

TEST(Records, OlderRecordsReadWithDefaultsAndWrongTypesThrow) {
  // A record of an earlier version: no timings, no navigator counters, no instruction.
  json old = finishedRecord();
  old.erase("navigator");
  old.erase("instruction");
  old["steps"][0].erase("seconds");
  const auto back = old.get<EpisodeRecord>();
  EXPECT_EQ(back.navigator.llm_calls, 0);
  EXPECT_EQ(back.steps[0].seconds.render, 0.0);

  json wrong = finishedRecord();
  wrong["metrics"]["TL"] = "oops";
  EXPECT_THROW(wrong.get<EpisodeRecord>(), json::exception);
  json no_metrics = finishedRecord();
  no_metrics.erase("metrics");
  EXPECT_THROW(no_metrics.get<EpisodeRecord>(), json::exception);
  json bad_point = finishedRecord();
  bad_point["path"][1] = json::array({1, 2});
  EXPECT_THROW(bad_point.get<EpisodeRecord>(), core::InputError);
}

TEST(Records, TraceLinesKeepEachStylesOwnKeys) {
  TraceRecord plus;
  plus.step = 2;
  plus.prompt = "Instruction: ...";
  plus.replies = {{"Action: A", 900, 40, 0.002, 1.5, false, 1}};
  plus.reask_error = "no action";
  plus.action = {"A", "move", "turn left", "action_line"};
  const json p = plus;
  EXPECT_FALSE(p.contains("style") || p.contains("options") || p.contains("history") ||
               p.contains("index0_rule") || p.contains("fallback_error"));
  EXPECT_EQ(p["reask_error"], "no action");
  EXPECT_EQ(p["replies"][0]["prompt_tokens"], 900);
  EXPECT_EQ(json(p.get<TraceRecord>()), p);

  TraceRecord smartway = plus;
  smartway.reask_error.reset();
  smartway.style = "smartway";
  smartway.options = {"A. stop", "B. go forward to Place 1"};
  smartway.image_places = {1};
  smartway.history = "step 0: go forward to Place 1";
  const json s = smartway;
  EXPECT_EQ(s["style"], "smartway");
  EXPECT_EQ(s["image_places"], json::array({1}));
  const auto back = s.get<TraceRecord>();
  ASSERT_TRUE(back.options.has_value());
  EXPECT_EQ(back.options->size(), 2u);
  EXPECT_EQ(json(back), s);
}

}  // namespace
}  // namespace smartway::eval
