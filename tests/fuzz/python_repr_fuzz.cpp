// libFuzzer harness: mllm::pythonStrOfJson (pythonJsonLoads, then pythonStr) and pythonRepr on
// arbitrary model replies (scripts/fuzz.sh): the smartway style reads a reply and prints its
// "New Planning" through them.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "core/errors.h"
#include "core/json_text.h"
#include "mllm/python_repr.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  bool refused = false;  // a refusal for nesting is ours (a limit), not a finding
  try {
    smartway::mllm::pythonStrOfJson(text);
  } catch (const smartway::core::InputError& e) {  // not JSON: the index-0 rule's case
    refused = std::string(e.what()).find("nested deeper") == std::string::npos;
  }
  // json.loads reads all of strict JSON, a leading BOM aside, and lone surrogate escapes: so must
  // pythonJsonLoads. (nlohmann ends a text at a NUL, which json.loads refuses.)
  const bool strict_rules_apply =
      text.rfind("\xEF\xBB\xBF", 0) != 0 && text.find('\0') == std::string::npos;
  if (refused && strict_rules_apply &&
      !nlohmann::ordered_json::parse(smartway::core::withLoneSurrogatesReplaced(text), nullptr,
                                     false)
           .is_discarded())
    __builtin_trap();
  const std::string repr = smartway::mllm::pythonRepr(text);
  if (repr.size() < 2 || repr.front() != repr.back() ||
      (repr.front() != '\'' && repr.front() != '"'))
    __builtin_trap();  // not a quoted literal
  for (const char c : repr)
    if (static_cast<unsigned char>(c) < 0x20) __builtin_trap();  // a control character left raw
  return 0;
}
