#include "runs/robot_step.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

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
  const RobotStepper robot(robotConfig(server));
  const fs::path state = dir / "episode.json";
  const std::string instruction = "Walk past the sofa and stop at the fridge.";

  const auto first = robot.step(dir / "pano", instruction, state, dir / "traces");
  ASSERT_EQ(first.kind, Decision::Kind::kMove);
  EXPECT_GT(first.distance_m, 0);
  const auto j = nlohmann::json::parse(first.toJson());
  EXPECT_EQ(j.at("action"), "move");
  EXPECT_NEAR(j.at("rotate_angle_rad").get<double>(), -core::degToRad(first.bearing_deg),
              1e-12);  // REP-103: CCW positive

  // The robot drove; the next panorama is taken where it stands (the same pictures will do here).
  const auto back = robot.step(dir / "pano", "", state);
  ASSERT_EQ(back.kind, Decision::Kind::kBacktrack);
  EXPECT_NEAR(std::abs(back.bearing_deg), 180.0, 1e-3);  // straight back the way it came
  EXPECT_NEAR(back.distance_m, first.distance_m, 1e-5);
  const auto s = nlohmann::json::parse(core::readFile(state));
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(s.at("pose").at("position").at(i).get<double>(), 0.0, 1e-5);  // back at the start
  EXPECT_EQ(s.at("navigator").at("plan"), "find the fridge");
  EXPECT_EQ(s.at("history").size(), 2u);

  EXPECT_EQ(robot.step(dir / "pano", instruction, state).kind, Decision::Kind::kStop);
  EXPECT_THROW(robot.step(dir / "pano", instruction, state),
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
  const RobotStepper robot(robotConfig(server));
  const fs::path state = dir / "episode.json";
  robot.step(dir / "pano", "go to the kitchen", state);
  const std::string saved = core::readFile(state);
  EXPECT_THROW(robot.step(dir / "pano", "another instruction", state), core::InputError);
  fs::remove(dir / "pano" / "depth_07.png");
  try {
    robot.step(dir / "pano", "", state);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("depth_07"), std::string::npos) << e.what();
  }
  EXPECT_EQ(core::readFile(state), saved);  // nothing lost
  core::writeFileAtomic(dir / "junk.json", "{\"format\": \"something else\"}");
  EXPECT_THROW(robot.step(dir / "pano", "x", dir / "junk.json"), core::InputError);
  EXPECT_THROW(robot.step(dir / "pano", "", dir / "new.json"),
               core::InputError);  // no instruction
  // A semantic tagger or a simulator navigator cannot run on a robot.
  for (const std::string bad : {"navigator: {tagger: {type: semantic}}",
                                "navigator: {type: oracle}", "candidates: graph"}) {
    const auto cfg = core::Config::fromString("candidates: free_space\n" + bad);
    EXPECT_THROW(RobotStepConfig::fromConfig(cfg.root()), core::ConfigError) << bad;
  }
}

// --serve: one model for every request; a bad request gets its error line, keeps its state file
// as it was, and the next request is served.
TEST(RobotStep, ServeAnswersEveryLineAndOutlivesBadRequests) {
  smartway::testing::TempDir dir;
  fixture::writeRobotCapture(turtlebot(), dir / "pano");
  LlmTestServer server([](const std::string&, int index) {
    if (index == 1) return smartway::testing::ScriptedReply(500, "{}");  // no retries: a failure
    return chatReply(index == 0 ? "Action: A" : "Action: Stop");
  });
  auto config = robotConfig(server);
  config.llm.max_retries = 0;
  const RobotStepper robot(config);
  const auto request = [&](const std::string& extra) {
    return "{\"images\": \"" + (dir / "pano").string() + "\", \"state\": \"" +
           (dir / "ep.json").string() + "\"" + extra + "}\n";
  };
  std::istringstream in(request(", \"instruction\": \"go to the sofa\"") +       // move
                        "\n  \nnot json\n" +                                     // skipped; 2
                        request(", \"instructions\": \"x\"") +                   // 2: unknown key
                        "{\"images\": \"" + (dir / "pano").string() + "\"}\n" +  // 2: no state
                        request(", \"instruction\": \"another\"") +  // 2: not its episode
                        request("") +                                // 1: LLM 500
                        std::string(100 * 1024, ' ') + "x\n" +       // 2: too long
                        request(""));                                // stop
  std::ostringstream out;
  EXPECT_EQ(serveRobotSteps(robot, in, out), 6);
  std::vector<nlohmann::json> replies;
  std::istringstream lines(out.str());
  for (std::string line; std::getline(lines, line);) replies.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(replies.size(), 8u) << out.str();
  EXPECT_EQ(replies[0].at("action"), "move");
  EXPECT_EQ(replies[0].at("step"), 0);
  for (int i : {1, 2, 3, 4}) EXPECT_EQ(replies[static_cast<size_t>(i)].at("exit_code"), 2) << i;
  EXPECT_NE(replies[2].at("error").get<std::string>().find("instructions"), std::string::npos);
  EXPECT_NE(replies[3].at("error").get<std::string>().find("\"state\""), std::string::npos);
  EXPECT_NE(replies[4].at("error").get<std::string>().find("another instruction"),
            std::string::npos);
  EXPECT_EQ(replies[5].at("exit_code"), 1);
  EXPECT_EQ(replies[6].at("exit_code"), 2);
  EXPECT_NE(replies[6].at("error").get<std::string>().find("longer than 64 KiB"),
            std::string::npos);
  EXPECT_EQ(replies[7].at("action"), "stop");  // the failed step left the state at step 1
  EXPECT_EQ(replies[7].at("step"), 1);
  EXPECT_EQ(server.requestCount(), 3);
}

}  // namespace
}  // namespace smartway::runs
