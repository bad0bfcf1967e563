// libFuzzer harness: nav::loadEpisodes on an arbitrary VLN-CE episode file and its gt file (the
// input is split at the first NUL byte: episodes, then gt).
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/errors.h"
#include "nav/episode.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  static const fs::path dir =
      fs::temp_directory_path() / ("smartway_fuzz_episodes_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string text(reinterpret_cast<const char*>(data), size);
  const size_t nul = text.find('\0');
  std::ofstream(dir / "val.json", std::ios::binary) << text.substr(0, nul);
  std::ofstream(dir / "val_gt.json", std::ios::binary)
      << (nul == std::string::npos ? "{}" : text.substr(nul + 1));
  try {
    smartway::nav::loadEpisodes(dir / "val.json", dir / "val_gt.json");
  } catch (const smartway::core::InputError&) {
  }
  return 0;
}
