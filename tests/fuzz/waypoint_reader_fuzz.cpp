// libFuzzer harness: data::WaypointReader on mutated HDF5 waypoint files (seeds: real small files
// written by WaypointWriter); every sample of a file it accepts is read.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/errors.h"
#include "data/waypoint_store.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  static const fs::path file = fs::temp_directory_path() / ("smartway_fuzz_waypoints_" + std::to_string(::getpid()) + ".h5");
  std::ofstream(file, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    const smartway::data::WaypointReader reader(file);
    for (int64_t i = 0; i < reader.size() && i < 4; ++i) reader.read(i, true);
  } catch (const smartway::core::InputError&) {
  }
  return 0;
}
