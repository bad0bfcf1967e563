// libFuzzer harness: runs::parseRobotState on an arbitrary navigate_step state file; a state it
// accepts must survive a write and a read unchanged in step count and history.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/errors.h"
#include "runs/robot_state.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  static const fs::path file =
      fs::temp_directory_path() / ("smartway_fuzz_state_" + std::to_string(::getpid()) + ".json");
  try {
    const auto s = smartway::runs::parseRobotState(
        std::string(reinterpret_cast<const char*>(data), size), "<fuzz>");
    smartway::runs::writeRobotState(file, s);
    const auto again = smartway::runs::readRobotState(file);
    if (again.step != s.step || again.history.size() != s.history.size() ||
        again.instruction != s.instruction)
      __builtin_trap();
  } catch (const smartway::core::InputError&) {
  }
  return 0;
}
