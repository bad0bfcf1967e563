// navigate_step: one SmartWay step on a robot's captured panorama (runs/robot_step.h).
//   navigate_step --config configs/robot/navigate_step.yaml --images DIR --instruction TEXT --state F
// prints the action as one JSON line, {"action": "move", "bearing_deg": ..., "distance_m": ...,
// "rotate_angle_rad": ...}, "backtrack" (the same fields) or "stop", and updates the state file.

#include <iostream>

#include "core/errors.h"
#include "core/run.h"
#include "runs/robot_step.h"

using namespace smartway;

int main(int argc, char** argv) {
  std::string images, instruction, state, trace;
  return core::runApp(
      "navigate_step",
      "One navigator step on a robot's 12 RGB + 12 depth views; prints the action as JSON", argc,
      argv,
      [&](core::AppFlags& flags) {
        flags
            .option(
                "--images", images,
                "Folder with rgb_00..rgb_11 (.png/.jpg) and depth_00..depth_11 (16-bit mm .png)")
            .required();
        flags.option("--instruction", instruction,
                     "The instruction (needed for the first step; later steps check it)");
        flags.option("--state", state, "The episode's state file (created on the first step)")
            .required();
        flags.option("--trace", trace, "Folder for the step's prompt/reply trace");
      },
      [&](core::Run& run) {
        const auto config = runs::RobotStepConfig::fromConfig(run.root());
        run.finishConfig();
        const auto action = runs::navigateStep(config, images, instruction, state, trace);
        std::cout << action.toJson() << std::endl;
        return 0;
      });
}
