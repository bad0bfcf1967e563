// libFuzzer harness: llm::parseChatResponse and llm::errorCodeOf on arbitrary server bodies.
#include <cstdint>
#include <string>

#include "llm/chat.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string body(reinterpret_cast<const char*>(data), size);
  try {
    const auto r = smartway::llm::parseChatResponse(body);
    if (r.prompt_tokens < 0 || r.completion_tokens < 0) __builtin_trap();
  } catch (const smartway::llm::LlmError&) {
  }
  smartway::llm::errorCodeOf(body);
  return 0;
}
