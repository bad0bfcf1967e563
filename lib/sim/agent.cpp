#include "sim/agent.h"

#include <cmath>
#include <sstream>

#include "core/config.h"
#include "core/errors.h"

namespace smartway::sim {

AgentConfig AgentConfig::fromConfig(const core::ConfigSection& s) {
  AgentConfig c;
  c.forward_step_m = s.getDouble("forward_step_m", c.forward_step_m, {0.0, 2.0, true});
  c.turn_angle_deg = s.getDouble("turn_angle_deg", c.turn_angle_deg, {0.0, 180.0, true});
  c.allow_sliding = s.getBool("allow_sliding", c.allow_sliding);
  return c;
}

Agent::Agent(const NavMesh& navmesh, AgentConfig config) : navmesh_(navmesh), config_(config) {}

void Agent::reset(const Vec3& position, double yaw) {
  if (!navmesh_.isNavigable(position)) {
    std::ostringstream s;
    s << "start position (" << position.x << ", " << position.y << ", " << position.z
      << ") is off the navmesh";
    throw core::InputError(s.str());
  }
  position_ = position;
  yaw_ = yaw;
}

StepResult Agent::forward(double length) {
  const Vec3 target = position_ + core::forwardOfYaw(yaw_) * static_cast<float>(length);
  const StepResult r = navmesh_.tryStep(position_, target, config_.allow_sliding);
  position_ = r.position;
  return r;
}

StepResult Agent::act(Action action) {
  switch (action) {
    case Action::MoveForward: return forward(config_.forward_step_m);
    case Action::TurnLeft: yaw_ += core::degToRad(config_.turn_angle_deg); break;
    case Action::TurnRight: yaw_ -= core::degToRad(config_.turn_angle_deg); break;
    case Action::Stop: break;
  }
  return {position_, false};
}

std::vector<StepResult> Agent::moveTo(double bearing, double distance) {
  yaw_ = core::wrapTwoPi(yaw_ - bearing);  // a clockwise bearing lowers the yaw
  std::vector<StepResult> steps;
  double left = distance;
  while (left > 1e-6) {
    const double step = std::min(left, config_.forward_step_m);
    steps.push_back(forward(step));
    left -= step;
  }
  return steps;
}

}  // namespace smartway::sim
