// libFuzzer harness: mllm::pythonStrOfJson and pythonRepr on arbitrary model replies
// (scripts/fuzz.sh): the smartway style prints a reply's "New Planning" through them.
#include <cstdint>
#include <string>

#include "core/errors.h"
#include "mllm/python_repr.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    smartway::mllm::pythonStrOfJson(text);
  } catch (const smartway::core::InputError&) {  // not JSON: the index-0 rule's case
  }
  const std::string repr = smartway::mllm::pythonRepr(text);
  if (repr.size() < 2 || repr.front() != repr.back() ||
      (repr.front() != '\'' && repr.front() != '"'))
    __builtin_trap();  // not a quoted literal
  for (const char c : repr)
    if (static_cast<unsigned char>(c) < 0x20) __builtin_trap();  // a control character left raw
  return 0;
}
