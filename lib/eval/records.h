#pragma once
// Layer eval: metrics as pure functions of arrays and paths. Never reads files, renders or runs
// networks.
//
// The records of a VLN run folder, each defined here once with its one JSON mapping (to_json /
// from_json, found by ADL). eval_vln writes them, the MLLM navigator writes the traces, and
// eval_vln's resume and the report read them back through these types (core/jsonl.h reads and
// appends the lines):
//   EpisodeRecord   one line of episodes.jsonl: a finished episode (metrics, dense path, steps,
//                   navigator counters, instruction) or a failed one (error, error_kind only)
//   EpisodeStep     one navigator step of it: pose, candidates, action, sub-steps, timings
//   NavigatorStats  a navigator's counters: an episode record's "navigator", metrics.json's
//                   "navigator_stats", the MLLM navigator's saved state
//   TraceRecord     one line of traces/<episode>.jsonl: what the MLLM was sent and answered
// Reading, a missing key that records of earlier versions lacked takes its default; a missing
// required key or a wrong type throws (nlohmann::json::exception, or core::InputError for a point
// that is not [x, y, z]); the JSONL reader names the file and line.
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "eval/vln_metrics.h"

namespace smartway::eval {

/// Per-episode counters of a navigator (all zero for the offline ones).
struct NavigatorStats {
  int64_t llm_calls = 0, cache_hits = 0, reasks = 0, fallbacks = 0, backtracks = 0;
  int64_t prompt_tokens = 0, completion_tokens = 0;
  double cost_usd = 0, llm_seconds = 0;
  NavigatorStats& operator+=(const NavigatorStats& other);
};
/// Its field names as keys. Reading, a missing key is 0 (records of runs before a counter
/// existed), null is all zero.
void to_json(nlohmann::json& j, const NavigatorStats& s);
void from_json(const nlohmann::json& j, NavigatorStats& s);

struct CandidateRecord {
  double bearing_deg = 0;  ///< clockwise from the agent's heading
  double distance_m = 0;
  float score = 0;
  std::vector<std::string> tags;
};

/// Seconds a step spent on each part (nav::StepRecord's timings).
struct StepSeconds {
  double render = 0, wait = 0, encode = 0, predict = 0, images = 0, tag = 0, navigate = 0, move = 0;
};

struct EpisodeStep {
  core::Vec3 position;  ///< where the step began
  double yaw = 0;
  std::vector<CandidateRecord> candidates;
  std::string action;  ///< move, stop, backtrack or reverse
  int candidate = -1;  ///< move: index into candidates
  int sub_steps = 0, collisions = 0;
  StepSeconds seconds;
  /// backtrack and reverse: the history step returned to and where it began.
  struct Backtrack {
    int history_step = -1;
    core::Vec3 position;
  };
  std::optional<Backtrack> backtrack_to;
};

struct EpisodeRecord {
  std::string episode_id, scene_id;
  std::optional<std::string> error;       ///< a failed episode: why (then only error_kind follows)
  std::optional<std::string> error_kind;  ///< an LLM failure: llm::failureKindName
  std::string instruction;
  VlnEpisodeMetrics metrics;
  bool stop_called = false;
  int actions = 0;                    ///< low-level actions taken
  std::vector<core::Vec3> path;       ///< start, then every sub-step position
  std::vector<double> path_distance;  ///< geodesic distance to the goal of every path position
  std::vector<int> move_ends;         ///< path index where each move ended
  std::vector<EpisodeStep> steps;
  NavigatorStats navigator;
  double seconds = 0;
  bool failed() const { return error.has_value(); }
};
void to_json(nlohmann::json& j, const CandidateRecord& c);
void from_json(const nlohmann::json& j, CandidateRecord& c);
void to_json(nlohmann::json& j, const StepSeconds& s);
void from_json(const nlohmann::json& j, StepSeconds& s);
void to_json(nlohmann::json& j, const EpisodeStep& s);
void from_json(const nlohmann::json& j, EpisodeStep& s);
void to_json(nlohmann::json& j, const EpisodeRecord& r);
void from_json(const nlohmann::json& j, EpisodeRecord& r);

/// One reply the MLLM gave (with a re-ask, a step has two).
struct TraceReply {
  std::string text;
  int64_t prompt_tokens = 0, completion_tokens = 0;
  double cost_usd = 0, latency_s = 0;
  bool cached = false;
  int attempts = 0;
};

struct TraceRecord {
  int step = 0;
  std::optional<std::string> style;  ///< "smartway"; the plus style writes none
  std::string prompt;                ///< every text part, images shown as placeholders
  std::optional<std::vector<std::string>> options;  ///< smartway: "A. ..." in letter order
  std::vector<std::string> images;  ///< the image files sent, beside the trace (traces/<episode>/)
  std::optional<std::vector<int>> image_places;  ///< smartway: the Place id of each image
  std::vector<TraceReply> replies;
  /// Why the reply was not taken as it came: smartway's index-0 rule; plus's re-ask and fallback.
  std::optional<std::string> index0_rule, reask_error, fallback_error;
  struct Action {
    std::string letter, kind, text, how;
  } action;
  std::string thought, planning;
  std::optional<std::string> history;  ///< smartway: the history text after this step
};
void to_json(nlohmann::json& j, const TraceReply& r);
void from_json(const nlohmann::json& j, TraceReply& r);
void to_json(nlohmann::json& j, const TraceRecord& t);
void from_json(const nlohmann::json& j, TraceRecord& t);

}  // namespace smartway::eval
