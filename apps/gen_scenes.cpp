// gen_scenes: writes N procedural houses, each as DIR/<house>.glb (any glTF viewer opens it),
// DIR/<house>.json (rooms, doors, objects with boxes) and DIR/<house>.navmesh (Recast cache).
// House i uses seed S + i, so a folder is reproducible from (N, S) and the config.
//   gen_scenes --count 4 --seed 7 --out data/houses [--config configs/sim/houses.yaml]
#include <spdlog/spdlog.h>

#include "core/errors.h"
#include "core/progress.h"
#include "core/run.h"
#include "sim/house_generator.h"
#include "sim/navmesh.h"

using namespace smartway;

int main(int argc, char** argv) {
  int count = 1;
  uint64_t seed = 0;
  bool skip_existing = true;
  return core::runApp(
      "gen_scenes", "Generate procedural houses (.glb + .json + .navmesh)", argc, argv,
      [&](core::AppFlags& flags) {
        flags.option("--count", count, "Number of houses").range(1, 100000);
        flags.option("--seed", seed, "Seed of the first house (house i uses seed + i)");
        flags.flag("!--overwrite", skip_existing, "Regenerate houses whose files already exist");
      },
      [&](core::Run& run) {
        if (!run.hasOutDir()) throw core::InputError("gen_scenes needs --out DIR");
        const auto house_cfg = sim::HouseGeneratorConfig::fromConfig(run.root().section("house"));
        const auto nav_cfg = sim::NavMeshConfig::fromConfig(run.root().section("navmesh"));
        run.finishConfig();
        const sim::HouseGenerator generator(house_cfg);
        core::Progress progress("gen_scenes", count, "house");
        for (int i = 0; i < count; ++i) {
          const std::string name = sim::houseName(seed + i);
          // Resumable: a complete house is skipped.
          if (skip_existing && sim::houseFilesComplete(run.outDir(), name)) {
            progress.advance();
            continue;
          }
          const sim::House house = generator.generate(seed + i, name);
          const sim::NavMesh navmesh = sim::NavMesh::build(house.scene, nav_cfg);
          sim::writeHouseFiles(run.outDir(), house, navmesh);
          spdlog::debug("{}: {} rooms, {} objects, {} triangles, navigable {:.1f} m^2", name,
                        house.rooms.size(), house.objects.size(), house.scene.triangleCount(),
                        navmesh.area());
          progress.advance();
        }
        return 0;
      });
}
