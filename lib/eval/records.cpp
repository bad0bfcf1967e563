#include "eval/records.h"

#include <nlohmann/json.hpp>

#include "core/json_io.h"
#include "eval/metrics_json.h"

namespace smartway::eval {
using nlohmann::json;

NavigatorStats& NavigatorStats::operator+=(const NavigatorStats& o) {
  llm_calls += o.llm_calls;
  cache_hits += o.cache_hits;
  reasks += o.reasks;
  fallbacks += o.fallbacks;
  backtracks += o.backtracks;
  prompt_tokens += o.prompt_tokens;
  completion_tokens += o.completion_tokens;
  cost_usd += o.cost_usd;
  llm_seconds += o.llm_seconds;
  return *this;
}

void to_json(json& j, const NavigatorStats& s) {
  j = {{"llm_calls", s.llm_calls},
       {"cache_hits", s.cache_hits},
       {"reasks", s.reasks},
       {"fallbacks", s.fallbacks},
       {"backtracks", s.backtracks},
       {"prompt_tokens", s.prompt_tokens},
       {"completion_tokens", s.completion_tokens},
       {"cost_usd", s.cost_usd},
       {"llm_seconds", s.llm_seconds}};
}

void from_json(const json& j, NavigatorStats& s) {
  s = {};
  if (j.is_null()) return;  // a record of a run before navigator stats
  s.llm_calls = j.value("llm_calls", s.llm_calls);
  s.cache_hits = j.value("cache_hits", s.cache_hits);
  s.reasks = j.value("reasks", s.reasks);
  s.fallbacks = j.value("fallbacks", s.fallbacks);
  s.backtracks = j.value("backtracks", s.backtracks);
  s.prompt_tokens = j.value("prompt_tokens", s.prompt_tokens);
  s.completion_tokens = j.value("completion_tokens", s.completion_tokens);
  s.cost_usd = j.value("cost_usd", s.cost_usd);
  s.llm_seconds = j.value("llm_seconds", s.llm_seconds);
}

void to_json(json& j, const CandidateRecord& c) {
  j = {{"bearing_deg", c.bearing_deg},
       {"distance_m", c.distance_m},
       {"score", c.score},
       {"tags", c.tags}};
}
void from_json(const json& j, CandidateRecord& c) {
  j.at("bearing_deg").get_to(c.bearing_deg);
  j.at("distance_m").get_to(c.distance_m);
  c.score = j.value("score", 0.f);
  c.tags = j.value("tags", std::vector<std::string>{});
}
void to_json(json& j, const StepSeconds& s) {
  j = {{"render", s.render}, {"wait", s.wait}, {"encode", s.encode},     {"predict", s.predict},
       {"images", s.images}, {"tag", s.tag},   {"navigate", s.navigate}, {"move", s.move}};
}
void from_json(const json& j, StepSeconds& s) {
  s.render = j.value("render", 0.0);
  s.wait = j.value("wait", 0.0);
  s.encode = j.value("encode", 0.0);
  s.predict = j.value("predict", 0.0);
  s.images = j.value("images", 0.0);
  s.tag = j.value("tag", 0.0);
  s.navigate = j.value("navigate", 0.0);
  s.move = j.value("move", 0.0);
}

namespace {
std::vector<core::Vec3> pointsFromJson(const json& j, const std::string& what) {
  std::vector<core::Vec3> points;
  for (const auto& p : j) points.push_back(core::vec3FromJson(p, what));
  return points;
}
template <typename T>
void putIf(json& j, const char* key, const std::optional<T>& value) {
  if (value) j[key] = *value;
}
template <typename T>
void getIf(const json& j, const char* key, std::optional<T>& value) {
  value.reset();
  if (j.contains(key)) value = j.at(key).get<T>();
}
}  // namespace

void to_json(json& j, const EpisodeStep& s) {
  j = {{"position", core::vec3Json(s.position)},
       {"yaw", s.yaw},
       {"candidates", s.candidates},
       {"action", s.action},
       {"candidate", s.candidate},
       {"sub_steps", s.sub_steps},
       {"collisions", s.collisions},
       {"seconds", s.seconds}};
  if (s.backtrack_to)
    j["backtrack_to"] = {{"history_step", s.backtrack_to->history_step},
                         {"position", core::vec3Json(s.backtrack_to->position)}};
}

void from_json(const json& j, EpisodeStep& s) {
  s = {};
  if (j.contains("position")) s.position = core::vec3FromJson(j.at("position"), "a step position");
  s.yaw = j.value("yaw", 0.0);
  s.candidates = j.value("candidates", std::vector<CandidateRecord>{});
  j.at("action").get_to(s.action);
  s.candidate = j.value("candidate", -1);
  s.sub_steps = j.value("sub_steps", 0);
  s.collisions = j.value("collisions", 0);
  s.seconds = j.value("seconds", StepSeconds{});
  if (j.contains("backtrack_to")) {
    const auto& b = j.at("backtrack_to");
    s.backtrack_to =
        EpisodeStep::Backtrack{core::intFromJson(b.at("history_step"), "history_step"),
                               core::vec3FromJson(b.at("position"), "a backtrack target")};
  }
}

void to_json(json& j, const EpisodeRecord& r) {
  j = {{"episode_id", r.episode_id}, {"scene_id", r.scene_id}};
  if (r.failed()) {
    j["error"] = *r.error;
    putIf(j, "error_kind", r.error_kind);
    return;
  }
  json path = json::array();
  for (const auto& p : r.path) path.push_back(core::vec3Json(p));
  j.update({{"instruction", r.instruction},
            {"metrics", r.metrics},
            {"stop_called", r.stop_called},
            {"actions", r.actions},
            {"path", path},
            {"path_distance", r.path_distance},
            {"move_ends", r.move_ends},
            {"steps", r.steps},
            {"navigator", r.navigator},
            {"seconds", r.seconds}});
}

void from_json(const json& j, EpisodeRecord& r) {
  r = {};
  j.at("episode_id").get_to(r.episode_id);
  r.scene_id = j.value("scene_id", "");
  if (j.contains("error")) {
    r.error = j.at("error").get<std::string>();
    getIf(j, "error_kind", r.error_kind);
    return;
  }
  r.instruction = j.value("instruction", "");
  j.at("metrics").get_to(r.metrics);
  r.stop_called = j.value("stop_called", false);
  r.actions = j.value("actions", 0);
  r.path = pointsFromJson(j.value("path", json::array()), "a path point");
  r.path_distance = j.value("path_distance", std::vector<double>{});
  r.move_ends = j.value("move_ends", std::vector<int>{});
  r.steps = j.value("steps", std::vector<EpisodeStep>{});
  r.navigator = j.value("navigator", json()).get<NavigatorStats>();
  r.seconds = j.value("seconds", 0.0);
}

void to_json(json& j, const TraceReply& r) {
  j = {{"text", r.text},
       {"prompt_tokens", r.prompt_tokens},
       {"completion_tokens", r.completion_tokens},
       {"cost_usd", r.cost_usd},
       {"latency_s", r.latency_s},
       {"cached", r.cached},
       {"attempts", r.attempts}};
}

void from_json(const json& j, TraceReply& r) {
  j.at("text").get_to(r.text);
  r.prompt_tokens = j.value("prompt_tokens", int64_t{0});
  r.completion_tokens = j.value("completion_tokens", int64_t{0});
  r.cost_usd = j.value("cost_usd", 0.0);
  r.latency_s = j.value("latency_s", 0.0);
  r.cached = j.value("cached", false);
  r.attempts = j.value("attempts", 0);
}

void to_json(json& j, const TraceRecord& t) {
  j = {{"step", t.step},
       {"prompt", t.prompt},
       {"images", t.images},
       {"replies", t.replies},
       {"action",
        {{"letter", t.action.letter},
         {"kind", t.action.kind},
         {"text", t.action.text},
         {"how", t.action.how}}},
       {"thought", t.thought},
       {"planning", t.planning}};
  putIf(j, "style", t.style);
  putIf(j, "options", t.options);
  putIf(j, "image_places", t.image_places);
  putIf(j, "index0_rule", t.index0_rule);
  putIf(j, "reask_error", t.reask_error);
  putIf(j, "fallback_error", t.fallback_error);
  putIf(j, "history", t.history);
}

void from_json(const json& j, TraceRecord& t) {
  t = {};
  j.at("step").get_to(t.step);
  t.prompt = j.value("prompt", "");
  t.images = j.value("images", std::vector<std::string>{});
  t.replies = j.value("replies", std::vector<TraceReply>{});
  if (j.contains("action")) {
    const auto& a = j.at("action");
    t.action = {a.value("letter", ""), a.value("kind", ""), a.value("text", ""),
                a.value("how", "")};
  }
  t.thought = j.value("thought", "");
  t.planning = j.value("planning", "");
  getIf(j, "style", t.style);
  getIf(j, "options", t.options);
  getIf(j, "image_places", t.image_places);
  getIf(j, "index0_rule", t.index0_rule);
  getIf(j, "reask_error", t.reask_error);
  getIf(j, "fallback_error", t.fallback_error);
  getIf(j, "history", t.history);
}

}  // namespace smartway::eval
