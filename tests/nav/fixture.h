#pragma once
// A folder with two procedural houses as gen_episodes writes them (mesh, sidecar, navmesh,
// navigation graph) and a few episodes in them, made once per test process.
#include <cstdio>
#include <filesystem>
#include <random>

#include "core/camera_rig.h"
#include "core/hash.h"
#include "core/image.h"
#include "data/nav_graph.h"
#include "nav/episode.h"
#include "nav/episode_generator.h"
#include "nav/scene_assets.h"
#include "sim/house_generator.h"
#include "testing/support.h"

namespace smartway::nav::fixture {

inline nav::EpisodeGeneratorConfig generatorConfig() {
  nav::EpisodeGeneratorConfig c;
  c.episodes_per_scene = 4;
  c.min_edges = 2;
  c.min_length_m = 3.0;
  return c;
}

struct World {
  smartway::testing::TempDir dir;
  std::vector<Episode> episodes;
  std::filesystem::path scenes() const { return dir / "scenes"; }
};

inline const World& world() {
  static World* w = [] {
    auto* world = new World();
    sim::HouseGeneratorConfig hc;
    hc.min_rooms = hc.max_rooms = 4;
    hc.furniture_max = 4;
    data::NavGraphConfig gc;
    gc.spacing_m = 1.5;
    gc.max_viewpoints = 40;
    for (uint64_t seed : {700, 701}) {
      const auto house = sim::HouseGenerator(hc).generate(seed, sim::houseName(seed));
      const auto navmesh = sim::NavMesh::build(house.scene);
      std::mt19937_64 rng(seed);
      data::writeNavGraphs(world->scenes() / (house.name + ".graph.json"),
                           {data::buildNavGraph(navmesh, house.name, gc, rng)});
      sim::writeHouseFiles(world->scenes(), house, navmesh);
      SceneCacheOptions so;
      so.scenes_dir = world->scenes();
      const auto assets = loadSceneAssets(house.name, so);
      std::mt19937_64 erng(seed + 1);
      const auto eps = generateEpisodes(*assets, *assets->graph, generatorConfig(), erng);
      world->episodes.insert(world->episodes.end(), eps.begin(), eps.end());
    }
    writeEpisodes(world->episodes, world->dir / "val.json.gz", world->dir / "val_gt.json.gz");
    return world;
  }();
  return *w;
}

// What a robot's capture node writes, from the first episode's start seen by `rig`: 12 RGB PNGs
// and 12 16-bit millimetre depth PNGs (rgb_00.png, depth_00.png, ...) in `folder`.
inline void writeRobotCapture(const core::CameraRigConfig& rig,
                              const std::filesystem::path& folder) {
  const auto& e = world().episodes.front();
  SceneCacheOptions so;
  so.scenes_dir = world().scenes();
  const auto scene = loadSceneAssets(e.scene_id, so);
  const auto pano = scene->renderer->renderPanorama(e.start_position, e.start_yaw, rig,
                                                    /*with_rgb=*/true, /*with_depth=*/true);
  char name[32];
  for (int k = 0; k < 12; ++k) {
    std::snprintf(name, sizeof name, "rgb_%02d.png", k);
    core::writePng(folder / name, pano.rgb[static_cast<size_t>(k)]);
    std::snprintf(name, sizeof name, "depth_%02d.png", k);
    core::writeDepthPng16(folder / name, pano.depth[static_cast<size_t>(k)]);
  }
}

}  // namespace smartway::nav::fixture
