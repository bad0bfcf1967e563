// libFuzzer harness: runs::parseStepRequest on an arbitrary `navigate_step --serve` request
// line; a request it accepts has its two required fields, and the error reply for any line's
// refusal is JSON that says the same.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "core/errors.h"
#include "runs/robot_state.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string line(reinterpret_cast<const char*>(data), size);
  try {
    const auto r = smartway::runs::parseStepRequest(line);
    if (r.images.empty() || r.state.empty()) __builtin_trap();
  } catch (const smartway::core::InputError& e) {
    const auto reply = nlohmann::json::parse(smartway::runs::stepErrorReply(e.what(), 2));
    if (reply.at("exit_code") != 2 || reply.at("error").get<std::string>().empty())
      __builtin_trap();
  }
  return 0;
}
