// navigate_step: one SmartWay step on a robot's captured panorama (runs/robot_step.h).
//   navigate_step --config configs/robot/navigate_step.yaml --images DIR --instruction TEXT --state F
// prints the action as one JSON line, {"action": "move", "bearing_deg": ..., "distance_m": ...,
// "rotate_angle_rad": ...}, "backtrack" (the same fields) or "stop", and updates the state file.
//   navigate_step --config ... --serve
// loads the predictor once and serves steps: one JSON request per line on stdin, one reply per
// line on stdout (runs::serveRobotSteps), until stdin ends.

#include <spdlog/spdlog.h>

#include <iostream>

#include "core/errors.h"
#include "core/run.h"
#include "runs/robot_step.h"

using namespace smartway;

int main(int argc, char** argv) {
  std::string images, instruction, state, trace;
  bool serve = false;
  return core::runApp(
      "navigate_step",
      "One navigator step on a robot's 12 RGB + 12 depth views; prints the action as JSON", argc,
      argv,
      [&](core::AppFlags& flags) {
        flags.option(
            "--images", images,
            "Folder with rgb_00..rgb_11 (.png/.jpg) and depth_00..depth_11 (16-bit mm .png)");
        flags.option("--instruction", instruction,
                     "The instruction (needed for the first step; later steps check it)");
        flags.option("--state", state, "The episode's state file (created on the first step)");
        flags.option("--trace", trace, "Folder for the step's prompt/reply trace");
        flags.flag(
            "--serve", serve,
            "Load the predictor once and serve steps: a JSON request per stdin line "
            "({\"images\", \"state\", \"instruction\", \"trace\"}), a reply per stdout line");
      },
      [&](core::Run& run) {
        if (serve && !(images.empty() && state.empty() && instruction.empty() && trace.empty()))
          throw core::InputError(
              "navigate_step: --serve takes images, state, instruction and trace in each request "
              "line, not as flags");
        if (!serve && (images.empty() || state.empty()))
          throw core::InputError(std::string("navigate_step: ") +
                                 (images.empty() ? "--images" : "--state") +
                                 " is required (or --serve, for requests on stdin)");
        auto config = runs::RobotStepConfig::fromConfig(run.root());
        run.finishConfig();
        const runs::RobotStepper stepper(std::move(config));
        if (serve) {
          const int failed = runs::serveRobotSteps(stepper, std::cin, std::cout);
          if (failed > 0) spdlog::info("navigate_step --serve: {} requests failed", failed);
          return 0;
        }
        std::cout << stepper.step(images, instruction, state, trace).toJson() << std::endl;
        return 0;
      });
}
