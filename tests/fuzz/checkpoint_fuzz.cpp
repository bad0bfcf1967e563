// libFuzzer harness: the torch files we read from outside: model::parseCheckpoint (train_waypoint
// checkpoints) and model::parseTensorDict (converted weights), on mutated files (seeds: real
// small ones). The first byte picks the parser.
#include <cstdint>
#include <string>

#include "core/errors.h"
#include "model/checkpoint.h"
#include "model/weights.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (data[0] & 1) {
      smartway::model::parseCheckpoint(bytes, "<fuzz>");
    } else {
      smartway::model::parseTensorDict(bytes, "<fuzz>");
    }
  } catch (const smartway::core::InputError&) {
  }
  return 0;
}
