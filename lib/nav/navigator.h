#pragma once
// Layer nav: episodes, the navigation loop, navigators, prompts. Never trains a network or
// writes datasets.
//
// The Navigator interface every navigator plugs into (the episode runner, nav/runner.h, calls
// it once per navigator step), and the two reference navigators of Table I:
//   random  a uniformly random choice among the candidates and STOP (the Random row)
//   oracle    the candidate with the smallest geodesic distance to the goal, STOP once inside
//             the success radius: an upper bound that measures the candidates, not the navigator
//   landmark  offline and text only: matches the instruction's landmarks and first turn word
//             to the candidates' object tags and bearings, STOP after moving to the last
//             landmark; the default when no MLLM is configured
//   mllm      SmartWay's MLLM navigator (nav/mllm_navigator.h), through an llm::Client
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/enum_names.h"
#include "core/geometry.h"
#include "core/image.h"
#include "nav/tagger.h"

namespace smartway::core {
class ConfigSection;
}
namespace smartway::llm {
class Client;
}

namespace smartway::nav {

struct Episode;
struct SceneAssets;

/// A place the agent may go next, relative to its pose.
struct Candidate {
  double bearing_rad = 0;  ///< clockwise from the agent's heading
  double distance_m = 0;
  core::Vec3 position;            ///< where the move aims (world metres)
  float score = 0;                ///< the predictor's softmax value (graph candidates: 1)
  std::vector<std::string> tags;  ///< object categories seen facing it, largest area first
  core::ImageU8 image;  ///< RGB facing it (the rig's RGB camera), when the navigator wants images
};

/// One earlier navigator step, as the navigator's history.
struct HistoryEntry {
  core::Vec3 position;  ///< where the step began
  double yaw = 0;
  Candidate chosen;        ///< the move taken (its image left out); a backtrack: towards its target
  core::Vec3 reached;      ///< where the move ended
  bool backtrack = false;  ///< the step went back to an earlier viewpoint
};

/// What a navigator sees at one step.
struct Observation {
  int step = 0;  ///< navigator step, from 0
  core::Vec3 position;
  double yaw = 0;
  std::string instruction;
  std::vector<Candidate> candidates;
  std::vector<HistoryEntry> history;  ///< the earlier steps, oldest first
  bool stop_allowed =
      true;  ///< the protocol takes a STOP now (smartway: from the third decision on)
};

struct Decision {
  /// kBacktrack walks the navmesh's shortest path to where history step `backtrack_to` began;
  /// kReverse is SmartWay's blind backtrack: turn around and walk the last move's distance
  /// (Policy: a pseudo candidate at angle pi, one_stage_prompt_manager.py), sliding as any move.
  enum class Kind { kMove, kStop, kBacktrack, kReverse } kind = Kind::kStop;
  int candidate = -1;     ///< kMove: index into the observation's candidates
  int backtrack_to = -1;  ///< kBacktrack: return to where history step k began
};
const char* decisionName(Decision::Kind kind);

/// Per-episode counters of a navigator (all zero for the offline ones).
struct NavigatorStats {
  int64_t llm_calls = 0, cache_hits = 0, reasks = 0, fallbacks = 0, backtracks = 0;
  int64_t prompt_tokens = 0, completion_tokens = 0;
  double cost_usd = 0, llm_seconds = 0;
  NavigatorStats& operator+=(const NavigatorStats& other);
};
/// The one JSON mapping of NavigatorStats (episodes.jsonl "navigator", metrics.json
/// "navigator_stats", the MLLM navigator's saved state): its field names as keys. Reading, a
/// missing key is 0 (records of runs before a counter existed); a wrong type throws.
void to_json(nlohmann::json& j, const NavigatorStats& s);
void from_json(const nlohmann::json& j, NavigatorStats& s);

/// A candidate's picture: none, a render facing its exact bearing (ours), or the fixed panorama
/// view nearest its bearing, two candidates in one 30-degree sector sharing it (SmartWay:
/// Policy_ViewSelection_VLNBERT.py, `img_idxes = (angle_idxes + 5) // 10`, 12 -> 0).
enum class CandidateImages { kNone, kFacing, kNearestView };
/// The panorama view (0..views-1) nearest a clockwise bearing, ties (a bearing half-way between
/// two views) to the clockwise one, as upstream's integer rounding does.
int nearestView(double bearing_rad, int views = 12);
/// A clockwise bearing in degrees in [0, 360) (a hair below 360 is 0): the key of upstream's
/// candidate order (ascending heatmap row).
double clockwiseDegrees(double bearing_rad);

/// The prompt rules of the MLLM navigator (`navigator.style`).
enum class PromptStyle {
  kPlus,      ///< ours: numbers in the options, score order, tolerant parser with one re-ask,
              ///< exact navmesh backtrack, strict json_schema
  kSmartway,  ///< SmartWay-Code 97af4df as it runs (nav/smartway_prompt.h)
};
inline constexpr core::EnumName<PromptStyle> kPromptStyleNames[] = {
    {PromptStyle::kPlus, "plus"},
    {PromptStyle::kSmartway, "smartway"},
};
inline const char* promptStyleName(PromptStyle style) {
  return core::enumName(kPromptStyleNames, style);
}

class Navigator {
 public:
  virtual ~Navigator() = default;
  virtual std::string name() const = 0;
  /// Called before an episode's first step. `scene` is shared and read-only.
  virtual void beginEpisode(const Episode& episode, const SceneAssets& scene,
                            double success_radius) {}
  virtual Decision decide(const Observation& observation) = 0;
  /// The tagger the runner should tag the candidates with, or null for no tags.
  virtual const Tagger* tagger() const { return nullptr; }
  /// What picture of each candidate the runner should attach (Candidate::image).
  virtual CandidateImages candidateImages() const { return CandidateImages::kNone; }
  /// Counters of the episode since beginEpisode.
  virtual NavigatorStats episodeStats() const { return {}; }
};

enum class BacktrackMode {
  kOff,   ///< no backtrack option (Table IV's "without backtrack" row)
  kLast,  ///< "Move back to last position in an opposite direction" (SmartWay)
  kAny,   ///< also "Move back to place k" for every earlier viewpoint (beyond the paper)
};
inline constexpr core::EnumName<BacktrackMode> kBacktrackModeNames[] = {
    {BacktrackMode::kOff, "off"},
    {BacktrackMode::kLast, "last"},
    {BacktrackMode::kAny, "any"},
};
/// What the MLLM navigator does when a reply stays unusable after one re-ask.
enum class Fallback { kStop, kForward };
inline constexpr core::EnumName<Fallback> kFallbackNames[] = {
    {Fallback::kStop, "stop"},
    {Fallback::kForward, "forward"},
};

/// Who chooses among the candidates (`navigator.type`).
enum class NavigatorType {
  kRandom,    ///< a seeded uniform choice
  kOracle,    ///< the candidate nearest the goal by geodesic distance (an upper bound)
  kLandmark,  ///< the offline text heuristic: instruction words against candidate tags
  kMllm,      ///< a multimodal LLM (nav/mllm_navigator.h)
};
inline constexpr core::EnumName<NavigatorType> kNavigatorTypeNames[] = {
    {NavigatorType::kRandom, "random"},
    {NavigatorType::kOracle, "oracle"},
    {NavigatorType::kLandmark, "landmark"},
    {NavigatorType::kMllm, "mllm"},
};
inline const char* navigatorTypeName(NavigatorType type) {
  return core::enumName(kNavigatorTypeNames, type);
}

struct NavigatorConfig {
  NavigatorType type = NavigatorType::kLandmark;
  uint64_t seed = 0;    ///< random: episode e draws from (seed, e)
  TaggerConfig tagger;  ///< landmark and mllm: the candidates' object tags
  // mllm only:
  PromptStyle style = PromptStyle::kPlus;  ///< `style: plus | smartway`
  std::string prompts =
      "configs/prompts/plus";  ///< the template folder (default: configs/prompts/<style>)
  BacktrackMode backtrack = BacktrackMode::kLast;  ///< `backtrack: last | off | any`
  Fallback fallback = Fallback::kStop;  ///< `fallback: stop | forward` (forward-most candidate)
  bool images = true;                   ///< send each candidate's RGB image
  bool trace_images = true;             ///< keep the sent images beside the traces
  /// Reads the `navigator` section (`tagger` is a subsection).
  static NavigatorConfig fromConfig(const core::ConfigSection& section);
  /// The defaults of a navigator type.
  static NavigatorConfig ofType(NavigatorType type, uint64_t seed = 0) {
    NavigatorConfig c;
    c.type = type;
    c.seed = seed;
    return c;
  }
};

/// What a run shares among its navigators.
struct NavigatorContext {
  std::shared_ptr<llm::Client> llm;      ///< mllm: the one client of the run
  std::shared_ptr<const Tagger> tagger;  ///< the one tagger of the run (made from config when null)
  std::filesystem::path trace_dir;       ///< mllm: traces/<episode>.jsonl go here ("" = none)
};

/// A new navigator (one per worker: navigators keep per-episode state). mllm needs context.llm.
std::unique_ptr<Navigator> makeNavigator(const NavigatorConfig& config,
                                         const NavigatorContext& context = {});

/// The object categories the instruction names, in the order it names them (whole words of
/// sim::categoryNames(), structure like floor and wall left out).
std::vector<std::string> instructionLandmarks(const std::string& instruction);
/// The first turn word of an instruction: "left", "right", "around", "straight" or "".
std::string instructionFirstTurn(const std::string& instruction);

}  // namespace smartway::nav
