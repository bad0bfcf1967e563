// libFuzzer harness: core::Config on arbitrary YAML, with --set overrides and typed reads.
#include <cstdint>
#include <string>

#include "core/config.h"
#include "core/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace smartway::core;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const size_t cut = text.find('\n');  // the first line doubles as one --set override
  try {
    const auto cfg = Config::fromString(
        text, "<fuzz>", {cut == std::string::npos ? std::string("a=1") : text.substr(0, cut)});
    const auto root = cfg.root();
    for (const auto& key : root.keys()) {
      try {
        root.getDouble(key, 0);
      } catch (const InputError&) {
      }
      try {
        root.getString(key, "");
      } catch (const InputError&) {
      }
      try {
        root.section(key).keys();
      } catch (const InputError&) {
      }
      try {
        root.getInts(key, {});
      } catch (const InputError&) {
      }
    }
    cfg.resolvedYaml();
  } catch (const InputError&) {
  }
  return 0;
}
