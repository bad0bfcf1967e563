// libFuzzer harness: mllm::parseReply on arbitrary model replies (scripts/fuzz.sh).
#include <cstdint>
#include <string>
#include <vector>

#include "mllm/reply_parser.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::vector<std::string> options = {
      "turn slight left (30 deg), 1.50 m; objects: sofa", "go forward (0 deg), 2.25 m", "Stop",
      "Move back to last position in an opposite direction"};
  const auto r =
      smartway::mllm::parseReply(std::string(reinterpret_cast<const char*>(data), size), options);
  if (r.ok && (r.option < 0 || r.option >= static_cast<int>(options.size())))
    __builtin_trap();                              // an option that does not exist
  if (!r.ok && r.error.empty()) __builtin_trap();  // unusable without a reason
  return 0;
}
