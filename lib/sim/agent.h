#pragma once
// Layer sim: scenes (Assimp), rendering (Embree), navmesh (Recast/Detour), agent, procedural
// houses. Never reads datasets, runs networks or follows instructions.
//
// Agent: a point agent on a NavMesh with habitat's discrete actions (docs/reference.md section 2)
// and the waypoint move the navigators use: rotate to a bearing, then walk in 0.25 m
// forward sub-steps with sliding, reporting each sub-step.
#include <vector>

#include "sim/navmesh.h"

namespace smartway::core {
class ConfigSection;
}

namespace smartway::sim {

enum class Action { Stop = 0, MoveForward = 1, TurnLeft = 2, TurnRight = 3 };

struct AgentConfig {
  double forward_step_m = 0.25;  ///< MOVE_FORWARD length, metres, (0, 2]
  double turn_angle_deg = 15.0;  ///< TURN_LEFT / TURN_RIGHT angle, degrees, (0, 180]
  bool allow_sliding = true;     ///< slide along walls (habitat default) or stop at them

  static AgentConfig fromConfig(const core::ConfigSection& section);
};

/// Thread safety: one Agent per episode and thread (it holds the pose); many Agents may share
/// one NavMesh.
class Agent {
 public:
  Agent(const NavMesh& navmesh, AgentConfig config = {});

  /// Places the agent; InputError when `position` is off the navmesh.
  void reset(const Vec3& position, double yaw);
  /// One discrete action. STOP does not move. Returns where the agent is afterwards.
  StepResult act(Action action);
  /// Turns by `bearing` (radians, clockwise positive) and walks `distance` metres in
  /// forward sub-steps of forward_step_m (the last one shorter), one StepResult each. As
  /// SmartWay-Code 97af4df's move (habitat_extensions/nav.py:91-107: the heading set at once,
  /// then the sub-steps, each position and collision recorded); its `int(distance //
  /// init_forward)` (nav.py:100) drops a remainder, which the heatmap's 0.25 m multiples never
  /// have; walking the remainder, for graph and baseline candidates, is ours.
  std::vector<StepResult> moveTo(double bearing, double distance);

  const Vec3& position() const { return position_; }
  double yaw() const { return yaw_; }
  const AgentConfig& config() const { return config_; }

 private:
  StepResult forward(double length);
  const NavMesh& navmesh_;
  AgentConfig config_;
  Vec3 position_;
  double yaw_ = 0.0;
};

}  // namespace smartway::sim
