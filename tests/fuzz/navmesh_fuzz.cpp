// libFuzzer harness: sim::NavMesh::load on an arbitrary navmesh cache file (seed: a generated
// house's), then the queries the runner makes on whatever it accepts, so a tile that passes the
// check but would send Detour outside its arrays shows up here.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>

#include "core/errors.h"
#include "sim/navmesh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  static const fs::path file = fs::temp_directory_path() /
                               ("smartway_fuzz_navmesh_" + std::to_string(::getpid()) + ".navmesh");
  std::ofstream(file, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    const auto nav = smartway::sim::NavMesh::load(file);
    const auto b = nav.bounds();
    std::mt19937_64 rng(size);
    smartway::core::Vec3 a = b.min;
    try {
      a = nav.randomPoint(rng);
    } catch (
        const std::runtime_error&) {  // documented: a main island too small to hit in 1000 tries
    }
    const auto c = nav.snap(b.center()).value_or(b.max);
    nav.geodesicDistance(a, c);
    nav.tryStep(a, c);
    nav.visible(a, b.max);
    nav.isNavigable(c);
  } catch (const smartway::core::InputError&) {
  }
  return 0;
}
