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
// The MLLM navigator comes with the MLLM issue.
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/image.h"

namespace smartway::core {
class ConfigSection;
}

namespace smartway::nav {

struct Episode;
struct SceneAssets;

/// A place the agent may go next, relative to its pose.
struct Candidate {
  double bearing_rad = 0;   ///< clockwise from the agent's heading
  double distance_m = 0;
  core::Vec3 position;      ///< where the move aims (world metres)
  float score = 0;          ///< the predictor's softmax value (graph candidates: 1)
  std::vector<std::string> tags;  ///< object categories seen facing it, largest area first
  core::ImageU8 image;      ///< RGB facing it (the rig's RGB camera), when the navigator wants images
};

/// One earlier navigator step, as the navigator's history.
struct HistoryEntry {
  core::Vec3 position;      ///< where the step began
  double yaw = 0;
  Candidate chosen;         ///< the move taken (its image left out)
  core::Vec3 reached;       ///< where the move ended
};

/// What a navigator sees at one step.
struct Observation {
  int step = 0;             ///< navigator step, from 0
  core::Vec3 position;
  double yaw = 0;
  std::string instruction;
  std::vector<Candidate> candidates;
  std::vector<HistoryEntry> history;  ///< the earlier steps, oldest first
};

struct Decision {
  enum class Kind { kMove, kStop } kind = Kind::kStop;
  int candidate = -1;       ///< index into the observation's candidates for kMove
};

class Navigator {
 public:
  virtual ~Navigator() = default;
  virtual std::string name() const = 0;
  /// Called before an episode's first step. `scene` is shared and read-only.
  virtual void beginEpisode(const Episode& episode, const SceneAssets& scene, double success_radius) {}
  virtual Decision decide(const Observation& observation) = 0;
  /// Whether the runner should tag the candidates (a semantic render per candidate).
  virtual bool wantsTags() const { return false; }
  /// Whether the runner should render an RGB image facing each candidate.
  virtual bool wantsImages() const { return false; }
};

struct NavigatorConfig {
  std::string type = "landmark"; ///< random, oracle, landmark
  uint64_t seed = 0;             ///< random: episode e draws from (seed, e)
  static NavigatorConfig fromConfig(const core::ConfigSection& section);
};

/// A new navigator (one per worker: navigators keep per-episode state).
std::unique_ptr<Navigator> makeNavigator(const NavigatorConfig& config);

/// The object categories the instruction names, in the order it names them (whole words of
/// sim::categoryNames(), structure like floor and wall left out).
std::vector<std::string> instructionLandmarks(const std::string& instruction);
/// The first turn word of an instruction: "left", "right", "around", "straight" or "".
std::string instructionFirstTurn(const std::string& instruction);

}  // namespace smartway::nav
