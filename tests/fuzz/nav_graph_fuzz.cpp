// libFuzzer harness: data::readNavGraphs on an arbitrary connectivity-graph JSON file.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/errors.h"
#include "data/nav_graph.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  static const fs::path file =
      fs::temp_directory_path() / ("smartway_fuzz_graph_" + std::to_string(::getpid()) + ".json");
  std::ofstream(file, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    for (const auto& [scan, g] : smartway::data::readNavGraphs(file)) {
      if (g.ids.size() != g.positions.size()) __builtin_trap();
      for (const auto& [a, b] : g.edges)  // every edge names two nodes of its graph
        if (a < 0 || b < 0 || a >= g.nodeCount() || b >= g.nodeCount()) __builtin_trap();
    }
  } catch (const smartway::core::InputError&) {
  }
  return 0;
}
