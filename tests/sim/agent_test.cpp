#include "sim/agent.h"

#include <gtest/gtest.h>

#include "core/errors.h"
#include "sim/fixtures.h"

namespace smartway::sim {
namespace {

class AgentTest : public ::testing::Test {
 protected:
  NavMesh nav = NavMesh::build(fixtures::wallScene());
  Vec3 start = *nav.snap({-2.f, 0.f, 2.f});
};

TEST_F(AgentTest, ForwardMovesAQuarterMetreAlongMinusZ) {
  Agent agent(nav);
  agent.reset(start, 0.0);
  const StepResult r = agent.act(Action::MoveForward);
  EXPECT_FALSE(r.collided);
  EXPECT_NEAR(start.z - agent.position().z, 0.25f, 1e-4);
  EXPECT_NEAR(agent.position().x, start.x, 1e-4);
}

TEST_F(AgentTest, TurnsAreFifteenDegrees) {
  Agent agent(nav);
  agent.reset(start, 0.0);
  agent.act(Action::TurnLeft);
  EXPECT_NEAR(agent.yaw(), core::degToRad(15.0), 1e-9);
  agent.act(Action::TurnRight);
  agent.act(Action::TurnRight);
  EXPECT_NEAR(agent.yaw(), core::degToRad(-15.0), 1e-9);
  agent.act(Action::Stop);
  EXPECT_EQ(agent.position(), start);
}

TEST_F(AgentTest, MoveToBearingWalksInSubSteps) {
  Agent agent(nav);
  agent.reset(start, 0.0);
  const auto steps = agent.moveTo(core::degToRad(90.0), 1.1);  // 90 deg right = +x
  ASSERT_EQ(steps.size(), 5u);                                 // 4 x 0.25 + 0.1
  for (const auto& s : steps) EXPECT_FALSE(s.collided);
  EXPECT_NEAR(agent.position().x - start.x, 1.1f, 1e-3);
  EXPECT_NEAR(agent.position().z, start.z, 1e-3);
  EXPECT_NEAR(agent.yaw(), core::wrapTwoPi(-core::kPi / 2), 1e-9);
}

TEST_F(AgentTest, WalkingIntoTheWallCollides) {
  Agent agent(nav);
  agent.reset(start, 0.0);
  const auto steps = agent.moveTo(0.0, 3.0);  // the wall is 2 m ahead (its face at z = 0.1)
  int collisions = 0;
  for (const auto& s : steps) collisions += s.collided;
  EXPECT_GE(collisions, 3);
  EXPECT_GT(agent.position().z, 0.15f);
}

TEST_F(AgentTest, StartOffTheNavmeshIsInputError) {
  Agent agent(nav);
  EXPECT_THROW(agent.reset({30.f, 0.f, 0.f}, 0.0), core::InputError);
}

}  // namespace
}  // namespace smartway::sim
