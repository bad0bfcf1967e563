// gen_episodes: synthetic R2R-style VLN-CE episodes in procedural houses.
//   gen_episodes --config configs/vln/gen_episodes.yaml --out data/episodes [--min-rooms-crossed 2]
// writes DIR/scenes/<house>.{glb,json,navmesh,graph.json} and DIR/<split>.json.gz +
// DIR/<split>_gt.json.gz (VLN-CE format), DIR/metrics.json. Finished houses are kept on a re-run
// (refused under other house, navmesh or graph settings: DIR/result_settings.json).
#include <spdlog/spdlog.h>

#include <random>

#include "core/config.h"
#include "core/errors.h"
#include "core/hash.h"
#include "core/json_io.h"
#include "core/progress.h"
#include "core/run.h"
#include "data/nav_graph.h"
#include "nav/episode_generator.h"
#include "nav/scene_assets.h"
#include "sim/house_generator.h"

using namespace smartway;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  int min_rooms = -1;
  return core::runApp(
      "gen_episodes", "Generate R2R-style episodes in procedural houses", argc, argv,
      [&](core::AppFlags& flags) {
        flags
            .option("--min-rooms-crossed", min_rooms,
                    "Rooms each path must enter after its start room")
            .range(0, 12);
      },
      [&](core::Run& run) {
        if (!run.hasOutDir()) throw core::InputError("gen_episodes needs --out DIR");
        const auto root = run.root();
        const auto house_cfg = sim::HouseGeneratorConfig::fromConfig(root.section("house"));
        const auto nav_cfg = sim::NavMeshConfig::fromConfig(root.section("navmesh"));
        const auto graph_cfg = data::NavGraphConfig::fromConfig(root.section("graph"));
        auto ep_cfg = nav::EpisodeGeneratorConfig::fromConfig(root.section("episodes"));
        if (min_rooms >= 0) ep_cfg.min_rooms_crossed = min_rooms;
        const auto houses = root.section("houses");
        const int count = houses.getInt("count", 4, core::Bounds::between(1, 10000));
        const int seed = houses.getInt("seed", 900, core::Bounds::atLeast(0));
        const std::string split = root.getString("split", "val_unseen");
        // A re-run keeps the finished houses, so it must build them as they were built (ours,
        // core/result_settings.h); the episodes are drawn afresh every run, and house i of a
        // seed is the same house at any count.
        core::ResultSettingsOptions kept_houses;
        kept_houses.results_file = "scenes";
        kept_houses.free_keys = {"threads", "houses.count", "episodes", "split"};
        run.finishConfig(kept_houses);
        const fs::path scenes = run.outDir() / "scenes";
        const sim::HouseGenerator generator(house_cfg);
        std::vector<nav::Episode> episodes;
        core::Progress progress("gen_episodes", count, "house");
        for (int i = 0; i < count; ++i) {
          const uint64_t s = static_cast<uint64_t>(seed) + i;
          const std::string name = sim::houseName(s);
          const fs::path graph_file = scenes / (name + ".graph.json");
          if (!sim::houseFilesComplete(scenes, name) || !fs::exists(graph_file)) {
            const sim::House house = generator.generate(s, name);
            const sim::NavMesh navmesh = sim::NavMesh::build(house.scene, nav_cfg);
            std::mt19937_64 rng(core::Fnv1a64().add(name).value());
            data::writeNavGraphs(graph_file, {data::buildNavGraph(navmesh, name, graph_cfg, rng)});
            sim::writeHouseFiles(scenes, house,
                                 navmesh);  // the navmesh last: the house is complete
          }
          nav::SceneCacheOptions so;
          so.scenes_dir = scenes;
          const auto assets = nav::loadSceneAssets(name, so);
          std::mt19937_64 rng(core::Fnv1a64().add(name + "/episodes").value());
          const auto found = nav::generateEpisodes(*assets, *assets->graph, ep_cfg, rng);
          if (static_cast<int>(found.size()) < ep_cfg.episodes_per_scene)
            spdlog::warn(
                "{}: {} of {} episodes (the graph has few paths of {}-{} edges and {}-{} m)", name,
                found.size(), ep_cfg.episodes_per_scene, ep_cfg.min_edges, ep_cfg.max_edges,
                ep_cfg.min_length_m, ep_cfg.max_length_m);
          episodes.insert(episodes.end(), found.begin(), found.end());
          progress.advance();
        }
        if (episodes.empty())
          throw core::InputError(
              "no episode found: loosen episodes.min_edges / min_length_m / min_rooms_crossed");
        nav::writeEpisodes(episodes, run.outDir() / (split + ".json.gz"),
                           run.outDir() / (split + "_gt.json.gz"));
        double length = 0;
        for (const auto& e : episodes) length += e.geodesic_distance;
        core::writeJsonAtomic(run.outDir() / "metrics.json",
                              {{"episodes", episodes.size()},
                               {"houses", count},
                               {"mean_geodesic_m", length / episodes.size()}});
        spdlog::info("wrote {} episodes ({} houses, mean geodesic {:.1f} m)", episodes.size(),
                     count, length / episodes.size());
        return 0;
      });
}
