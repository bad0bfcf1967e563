#include "runs/robot_step.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/errors.h"
#include "core/image.h"
#include "nav/fixture.h"
#include "testing/llm_server.h"

namespace smartway::runs {
namespace {
using namespace smartway::nav;
namespace fs = std::filesystem;
using smartway::testing::chatReply;
using smartway::testing::LlmTestServer;

core::CameraRigConfig turtlebot() {
  return core::CameraRigConfig::fromConfig(
      core::Config::fromFile("configs/camera/turtlebot4_oakd_pro.yaml").root());
}

RobotStepConfig robotConfig(const LlmTestServer& server) {
  const auto cfg = core::Config::fromString(
      "camera: {include: " +
      (smartway::testing::projectRoot() / "configs/camera/turtlebot4_oakd_pro.yaml").string() +
      "}\ncandidates: free_space\nllm: {base_url: " + server.baseUrl() +
      ", api_key_env: '', cache: off, retry_base_s: 0.01}\n");
  return RobotStepConfig::fromConfig(cfg.root());
}

TEST(RobotStep, MoveBacktrackStopThroughTheStateFile) {
  smartway::testing::TempDir dir;
  fixture::writeRobotCapture(turtlebot(), dir / "pano");
  LlmTestServer server(
      {chatReply(R"({"thought": "t", "new_planning": "find the fridge", "action": "A"})"),
       chatReply("Action: Move back to last position in an opposite direction"),
       chatReply("Action: Stop")});
  const auto c = robotConfig(server);
  const fs::path state = dir / "episode.json";
  const std::string instruction = "Walk past the sofa and stop at the fridge.";

  const auto first = navigateStep(c, dir / "pano", instruction, state, dir / "traces");
  ASSERT_EQ(first.kind, Decision::Kind::kMove);
  EXPECT_GT(first.distance_m, 0);
  const auto j = nlohmann::json::parse(first.toJson());
  EXPECT_EQ(j.at("action"), "move");
  EXPECT_NEAR(j.at("rotate_angle_rad").get<double>(), -core::degToRad(first.bearing_deg),
              1e-12);  // REP-103: CCW positive

  // The robot drove; the next panorama is taken where it stands (the same pictures will do here).
  const auto back = navigateStep(c, dir / "pano", "", state);
  ASSERT_EQ(back.kind, Decision::Kind::kBacktrack);
  EXPECT_NEAR(std::abs(back.bearing_deg), 180.0, 1e-3);  // straight back the way it came
  EXPECT_NEAR(back.distance_m, first.distance_m, 1e-5);
  const auto s = nlohmann::json::parse(core::readFile(state));
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(s.at("pose").at("position").at(i).get<double>(), 0.0, 1e-5);  // back at the start
  EXPECT_EQ(s.at("navigator").at("plan"), "find the fridge");
  EXPECT_EQ(s.at("history").size(), 2u);

  EXPECT_EQ(navigateStep(c, dir / "pano", instruction, state).kind, Decision::Kind::kStop);
  EXPECT_THROW(navigateStep(c, dir / "pano", instruction, state),
               core::InputError);  // already stopped
  EXPECT_EQ(server.requestCount(), 3);
  EXPECT_NE(server.bodies()[2].find("Step 2: Move back to last position"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "traces" / "robot_step_0.jsonl"));
}

TEST(RobotStep, TheShippedConfigResolves) {
  const auto cfg = core::Config::fromFile("configs/robot/navigate_step.yaml");
  const auto c = RobotStepConfig::fromConfig(cfg.root());
  EXPECT_NO_THROW(cfg.checkAllKeysUsed());
  EXPECT_EQ(c.runner.rig.camera_height_m, 0.70);
  EXPECT_EQ(c.navigator.tagger.type, TaggerType::kNone);
  EXPECT_EQ(c.llm.base_url, "https://api.openai.com/v1");
}

TEST(RobotStep, BadInputIsRefusedAndTheStateKept) {
  smartway::testing::TempDir dir;
  fixture::writeRobotCapture(turtlebot(), dir / "pano");
  LlmTestServer server({chatReply("Action: A")});
  const auto c = robotConfig(server);
  const fs::path state = dir / "episode.json";
  navigateStep(c, dir / "pano", "go to the kitchen", state);
  const std::string saved = core::readFile(state);
  EXPECT_THROW(navigateStep(c, dir / "pano", "another instruction", state), core::InputError);
  fs::remove(dir / "pano" / "depth_07.png");
  try {
    navigateStep(c, dir / "pano", "", state);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("depth_07"), std::string::npos) << e.what();
  }
  EXPECT_EQ(core::readFile(state), saved);  // nothing lost
  core::writeFileAtomic(dir / "junk.json", "{\"format\": \"something else\"}");
  EXPECT_THROW(navigateStep(c, dir / "pano", "x", dir / "junk.json"), core::InputError);
  EXPECT_THROW(navigateStep(c, dir / "pano", "", dir / "new.json"),
               core::InputError);  // no instruction
  // A semantic tagger or a simulator navigator cannot run on a robot.
  for (const std::string bad : {"navigator: {tagger: {type: semantic}}",
                                "navigator: {type: oracle}", "candidates: graph"}) {
    const auto cfg = core::Config::fromString("candidates: free_space\n" + bad);
    EXPECT_THROW(RobotStepConfig::fromConfig(cfg.root()), core::ConfigError) << bad;
  }
}

}  // namespace
}  // namespace smartway::runs
