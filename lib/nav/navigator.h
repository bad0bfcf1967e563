#pragma once
// Layer nav: episodes, the episode loop, the offline navigators and taggers. Never calls an LLM,
// trains a network or writes datasets.
//
// The Navigator interface every navigator plugs into (the episode runner, nav/runner.h, calls
// it once per navigator step), what a navigator needs of the runner (NavigatorNeeds, declared
// once per type in its registry entry, nav/navigator_registry.h), and the navigator config.
// Navigator types (`navigator.type`):
//   random    a uniformly random choice among the candidates and STOP (Table I's Random row)
//   oracle    the candidate with the smallest geodesic distance to the goal, STOP once inside
//             the success radius: an upper bound that measures the candidates, not the navigator
//   landmark  offline and text only: matches the instruction's landmarks and first turn word
//             to the candidates' object tags and bearings, STOP after moving to the last
//             landmark; the default when no MLLM is configured
//   mllm      SmartWay's MLLM navigator (mllm/mllm_navigator.h), through an llm::Client
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/enum_names.h"
#include "core/geometry.h"
#include "core/image.h"
#include "eval/records.h"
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
  /// (a pseudo candidate at angle pi, one_stage_prompt_manager.py:81-87), sliding as any move.
  enum class Kind { kMove, kStop, kBacktrack, kReverse } kind = Kind::kStop;
  int candidate = -1;     ///< kMove: index into the observation's candidates
  int backtrack_to = -1;  ///< kBacktrack: return to where history step k began
};
const char* decisionName(Decision::Kind kind);

/// Per-episode counters of a navigator, with their one JSON mapping (eval/records.h).
using NavigatorStats = eval::NavigatorStats;

/// A candidate's picture: none, a render facing its exact bearing (ours), or the fixed panorama
/// view nearest its bearing, two candidates in one 30-degree sector sharing it (SmartWay:
/// Policy_ViewSelection_VLNBERT.py:286-287, `img_idxes = (angle_idxes + 5) // 10`, 12 -> 0).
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
  kSmartway,  ///< SmartWay-Code 97af4df as it runs (mllm/smartway_prompt.h)
};
inline constexpr core::EnumName<PromptStyle> kPromptStyleNames[] = {
    {PromptStyle::kPlus, "plus"},
    {PromptStyle::kSmartway, "smartway"},
};
inline const char* promptStyleName(PromptStyle style) {
  return core::enumName(kPromptStyleNames, style);
}

/// What a navigator needs of the runner, declared once per navigator type (its registry entry,
/// nav/navigator_registry.h) and read by the runner once per episode.
struct NavigatorNeeds {
  CandidateImages images = CandidateImages::kNone;  ///< the picture attached to each candidate
  bool tags = false;       ///< each candidate's object tags, by RunnerConfig::tagger
  bool history = false;    ///< Observation::history (left empty otherwise)
  bool llm = false;        ///< an llm::Client (NavigatorContext::llm)
  bool simulator = false;  ///< the episode's goal or the scene's navmesh: never on a robot
};

class Navigator {
 public:
  explicit Navigator(NavigatorNeeds needs = {}) : needs_(needs) {}
  virtual ~Navigator() = default;
  virtual std::string name() const = 0;
  /// What the runner gives this navigator: its registry entry's declaration.
  const NavigatorNeeds& needs() const { return needs_; }
  /// Called before an episode's first step. `scene` is shared and read-only.
  virtual void beginEpisode(const Episode& episode, const SceneAssets& scene,
                            double success_radius) {}
  virtual Decision decide(const Observation& observation) = 0;
  /// Counters of the episode since beginEpisode.
  virtual NavigatorStats episodeStats() const { return {}; }

 private:
  NavigatorNeeds needs_;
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
  kMllm,      ///< a multimodal LLM (mllm/mllm_navigator.h)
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

/// What a run gives the navigators it makes.
struct NavigatorContext {
  std::shared_ptr<llm::Client> llm;  ///< needs.llm: the one client of the run
  std::filesystem::path trace_dir;   ///< mllm: traces/<episode>.jsonl go here ("" = none)
};

/// The object categories the instruction names, in the order it names them (whole words of
/// sim::categoryNames(), structure like floor and wall left out).
std::vector<std::string> instructionLandmarks(const std::string& instruction);
/// The first turn word of an instruction that nav::kLandmarkTurnWords knows, or "".
std::string instructionFirstTurn(const std::string& instruction);

}  // namespace smartway::nav
