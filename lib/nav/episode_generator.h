#pragma once
// Layer nav: episodes, the episode loop, the offline navigators and taggers. Never calls an LLM,
// trains a network or writes datasets.
//
// Synthetic R2R-style episodes in procedural houses (gen_episodes). The reference path is a
// shortest path over the house's navigation graph with `min_edges`..`max_edges` edges and a
// length in [min_length_m, max_length_m] (R2R-like: 3-7 edges, 5-20 m); the gt locations follow
// the navmesh path between its viewpoints every 0.25 m; the goal is the last viewpoint with a
// 3.0 m radius. The instruction is English made from the house sidecar and the path: the room
// left, turns (from the path's turn angles), landmarks passed (objects within `landmark_m` of a
// path point in the object's own room, i.e. seen from the path) and the stop landmark in the
// goal room, with varied phrasing, e.g.
//   "Walk out of the bedroom and turn left. Go past the sofa and stop next to the fridge in the
//    kitchen."
#include <random>
#include <string>
#include <vector>

#include "data/nav_graph.h"
#include "nav/episode.h"
#include "nav/scene_assets.h"

namespace smartway::core {
class ConfigSection;
}

namespace smartway::nav {

struct EpisodeGeneratorConfig {
  int episodes_per_scene = 10;                     ///< [1, 10000]
  int min_edges = 3, max_edges = 7;                ///< graph edges of the reference path, [1, 50]
  double min_length_m = 5.0, max_length_m = 20.0;  ///< reference path length, metres
  int min_rooms_crossed = 0;   ///< rooms entered after the start room, [0, 12] (robot protocol: 2)
  double goal_radius_m = 3.0;  ///< success radius stored in the episode, metres
  double landmark_m = 1.5;     ///< an object this close to the path (horizontally) is "passed"
  double location_step_m = 0.25;  ///< spacing of the gt locations, metres
  int attempts = 4000;            ///< start/goal draws per scene before giving up, >= 1

  static EpisodeGeneratorConfig fromConfig(const core::ConfigSection& section);
};

/// Turn word of a signed turn angle (radians, clockwise = right positive): "straight",
/// "slight right", "right", "sharp right", "around", and the left ones.
std::string turnWord(double turn_rad);
/// Signed turn angle at path point i (1 <= i < n-1) of a horizontal path, radians, right positive.
double turnAngle(const std::vector<core::Vec3>& path, size_t i);

/// Up to `episodes_per_scene` episodes in one scene (fewer when the graph has no such paths).
/// Episode ids are "<scene>_<k>".
std::vector<Episode> generateEpisodes(const SceneAssets& scene, const data::NavGraph& graph,
                                      const EpisodeGeneratorConfig& config, std::mt19937_64& rng);

/// The words an instruction may name, for checking: the landmark categories and room types.
struct InstructionFacts {
  std::vector<std::string> landmarks, rooms, turns;
};
/// The instruction of a path and the facts it names.
std::string describePath(const SceneAssets& scene, const std::vector<core::Vec3>& path,
                         const EpisodeGeneratorConfig& config, std::mt19937_64& rng,
                         InstructionFacts* facts = nullptr);

}  // namespace smartway::nav
