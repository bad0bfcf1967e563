#pragma once
// Layer runs: run orchestration: eval_vln, the robot step, the run's navigators. Never trains
// a network or writes datasets.
//
// The robot step interface (apps/navigate_step): one navigator step on images a robot captured.
// In: 12 RGB views `rgb_00 ... rgb_11` (.png or .jpg) and 12 depth views `depth_00 ... depth_11`
// (.png, 16-bit millimetres, as the OAK-D publishes), view k facing k * 30 deg clockwise of the
// robot's heading (docs/reference.md section 1), sized as `camera` says (the TurtleBot 4 preset).
// It predicts waypoints, asks the navigator and returns the action for RotateAngle +
// DriveDistance; a state file carries the episode between calls: the instruction, the robot's
// dead-reckoned poses (start = origin, heading 0; the toolkit's Y-up frame), the history, and
// the navigator's memory (plan, history lines, counters). The state is written atomically, so a
// call killed part-way leaves the previous state.
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>

#include "llm/client.h"
#include "model/precision.h"
#include "nav/navigator.h"
#include "nav/runner.h"
#include "runs/navigators.h"

namespace smartway::core {
class ConfigSection;
}
namespace smartway::model {
class WaypointModel;
class PanoramaPredictor;
}  // namespace smartway::model

namespace smartway::runs {

struct RobotStepConfig {
  std::filesystem::path checkpoint;  ///< the waypoint predictor (predicted candidates)
  std::optional<model::PrecisionConfig> precision;  ///< `precision`: replaces the checkpoint's
  nav::CandidateSource candidates =
      nav::CandidateSource::kPredicted;  ///< predicted, free_space or uniform
  nav::RunnerConfig runner;              ///< the rig (`camera`) and candidate settings
  nav::NavigatorConfig navigator;  ///< default type mllm, tagger none (no simulator on a robot)
  llm::ClientConfig llm;
  /// Reads `checkpoint`, `candidates`, `camera`, `navigator`, `llm`, `eval`.
  static RobotStepConfig fromConfig(const core::ConfigSection& root);
};

struct RobotAction {
  nav::Decision::Kind kind = nav::Decision::Kind::kStop;
  double bearing_deg = 0;  ///< clockwise (to the right) from the current heading
  double distance_m = 0;
  int step = 0;  ///< navigator step, from 0
  /// {"action": "move" | "backtrack" | "stop", "bearing_deg", "distance_m", "rotate_angle_rad"
  ///  (REP-103: counter-clockwise positive, for RotateAngle), "step"}.
  std::string toJson() const;
};

/// A robot's steps with the predictor loaded once. navigate_step makes one per call; `navigate_step
/// --serve` makes one for all the requests it reads, since LibTorch's start and the checkpoint's
/// load are most of a one-shot call (ours; README "navigate_step").
class RobotStepper {
 public:
  /// Makes the LLM client and the tagger (InputError for a missing API key or tagging model),
  /// then loads the checkpoint's model for the rig when the candidates are predicted.
  explicit RobotStepper(RobotStepConfig config);
  ~RobotStepper();
  RobotStepper(const RobotStepper&) = delete;
  RobotStepper& operator=(const RobotStepper&) = delete;

  /// Runs one step. `state_file` absent = a new episode with `instruction`; present = the next
  /// step (InputError when it holds another instruction, an episode that already stopped, or is
  /// not a state file). `trace_dir` "" = no trace. The state file is written only when the step
  /// succeeds.
  RobotAction step(const std::filesystem::path& images_dir, const std::string& instruction,
                   const std::filesystem::path& state_file,
                   const std::filesystem::path& trace_dir = {}) const;

 private:
  RobotStepConfig config_;
  RunNavigators navigators_;  ///< the client and the tagger every step shares
  std::unique_ptr<model::WaypointModel> model_;
  std::unique_ptr<model::PanoramaPredictor> predictor_;
};

/// `navigate_step --serve`: one request per line of `in`, a JSON object {"images": DIR, "state":
/// FILE, "instruction": TEXT (needed for an episode's first step), "trace": DIR (optional)}, and
/// one reply per line of `out`, flushed: the step's action (RobotAction::toJson) or {"error":
/// MESSAGE, "exit_code": 2 for bad input (a malformed request included), 1 for a runtime failure
/// (the LLM unreachable after its retries)}. A failed request leaves its state file as it was and
/// the next request is served. Blank lines are skipped; a line over 64 KiB is refused (exit_code
/// 2) without being held whole. Returns at the end of `in`: the number of requests that failed.
int serveRobotSteps(const RobotStepper& stepper, std::istream& in, std::ostream& out);

}  // namespace smartway::runs
