#pragma once
// Layer runs: run orchestration: eval_vln, the robot step, the run's navigators. Never trains
// a network or writes datasets.
//
// navigate_step's outside input. Its state file (format "smartway.navigate_step.v1"): the
// episode a robot is in between two calls. It comes from disk, so it is parsed as outside input:
// every field checked, an InputError naming the file otherwise (fuzzed:
// tests/fuzz/robot_state_fuzz.cpp). And `--serve`'s request lines, which come from the robot's
// node (fuzzed: tests/fuzz/robot_request_fuzz.cpp).
#include <filesystem>
#include <string>
#include <vector>

#include "nav/navigator.h"

namespace smartway::runs {

struct RobotState {
  std::string instruction;
  int step = 0;         ///< navigator steps taken: the history's size (+1 once stopped)
  bool done = false;    ///< the navigator stopped
  core::Vec3 position;  ///< dead-reckoned, start = origin (the toolkit's Y-up frame)
  double yaw = 0;       ///< rad
  std::vector<nav::HistoryEntry> history;
  std::string navigator;  ///< MllmNavigator::saveState ("" = none yet)
};

/// Parses the text of a state file; InputError (naming `source`) if it is not one.
RobotState parseRobotState(const std::string& text, const std::string& source);
RobotState readRobotState(const std::filesystem::path& file);
/// Writes atomically: a call killed part-way leaves the previous state.
void writeRobotState(const std::filesystem::path& file, const RobotState& state);

/// One `navigate_step --serve` request: the one-shot call's flags.
struct StepRequest {
  std::filesystem::path images, state, trace;  ///< trace "" = none
  std::string instruction;                     ///< "" = the state file's
};

/// Parses a request line, a JSON object of strings: "images" and "state" (required),
/// "instruction" and "trace". InputError names what is wrong (not JSON, a key unknown or not a
/// string, a required one missing).
StepRequest parseStepRequest(const std::string& line);

/// The reply line of a request that failed: {"error": message, "exit_code": exit_code}. Bytes of
/// `message` that are not UTF-8 (it may quote the request) become U+FFFD, so the line is JSON.
std::string stepErrorReply(const std::string& message, int exit_code);

}  // namespace smartway::runs
