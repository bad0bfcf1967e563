#pragma once
// Layer nav: episodes, the episode loop, the offline navigators and taggers. Never calls an LLM,
// trains a network or writes datasets.
//
// SceneAssets: everything the episodes of one scene share, loaded once and then read-only: the
// mesh, its navmesh (the <mesh>.navmesh file beside it, else built: sim::sceneNavMesh), a
// renderer, the house sidecar's rooms and objects when there is one (<stem>.json) and the
// navigation graph when there is one (<stem>.graph.json, habitat connectivity-graph format).
//
// Thread safety: a SceneCache may be asked from several threads at once (one load per scene);
// the SceneAssets it hands out are immutable and their navmesh and renderer queries are safe
// from several threads (sim/navmesh.h, sim/renderer.h).
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "data/nav_graph.h"
#include "sim/navmesh.h"
#include "sim/renderer.h"
#include "sim/scene.h"

namespace smartway::nav {

struct Episode;

/// A piece of furniture or room of a house sidecar (world metres, axis-aligned boxes).
struct SceneObjectBox {
  std::string name, category, room;
  core::Vec3 min, max;
};
struct SceneRoom {
  std::string name, type;
  float min_x = 0, min_z = 0, max_x = 0, max_z = 0;
  bool contains(const core::Vec3& p) const {
    return p.x >= min_x && p.x <= max_x && p.z >= min_z && p.z <= max_z;
  }
};

struct SceneAssets {
  std::string scene_id;
  std::filesystem::path mesh_path;
  sim::Scene scene;
  std::unique_ptr<sim::NavMesh> navmesh;
  std::unique_ptr<sim::Renderer> renderer;  ///< refers to `scene`: SceneAssets never moves
  std::vector<SceneRoom> rooms;             ///< empty without a sidecar
  std::vector<SceneObjectBox> objects;      ///< furniture (floor, walls and ceiling left out)
  std::optional<data::NavGraph> graph;

  /// The room holding `p`, or nullptr.
  const SceneRoom* roomAt(const core::Vec3& p) const;
};

struct SceneCacheOptions {
  std::filesystem::path scenes_dir;      ///< where scene ids resolve (nav::resolveScenePath)
  sim::UpAxis up_axis = sim::UpAxis::Y;  ///< MP3D meshes are Z-up; procedural houses Y-up
  sim::NavMeshConfig navmesh;
  int render_threads = 1;  ///< threads of each scene's renderer
};

class SceneCache {
 public:
  explicit SceneCache(SceneCacheOptions options);
  /// The scene's assets, loading them on first use. InputError for a missing or broken scene,
  /// remembered: its other episodes fail at once instead of each loading it again.
  std::shared_ptr<const SceneAssets> get(const std::string& scene_id);
  /// Forgets the scene, so its memory goes when the last holder of its assets lets go (an MP3D
  /// scan's decoded textures are hundreds of MB); a later get loads it again (a failed one too).
  void release(const std::string& scene_id);

 private:
  SceneCacheOptions options_;
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<std::once_flag>> once_;
  std::map<std::string, std::shared_ptr<const SceneAssets>> loaded_;
  std::map<std::string, std::string> failed_;  ///< scene id -> why its load failed
};

/// The files the scenes of `episodes` run on, resolved before any episode runs.
struct SceneFiles {
  /// Scene id -> the navmesh file it runs on (sim::navMeshFileOf beside the scene's mesh), for
  /// every scene whose mesh resolves; a file that does not exist means the navmesh is built.
  std::map<std::string, std::filesystem::path> navmesh;
  /// Scene id -> why it resolves to no mesh (resolveScenePath's error); its episodes fail.
  std::map<std::string, std::string> missing;
};
/// InputError for a scene id that would leave `scenes_dir` (checkSceneId).
SceneFiles resolveSceneFiles(const std::vector<Episode>& episodes,
                             const std::filesystem::path& scenes_dir);

/// Loads one scene's assets (what SceneCache::get does once per scene).
std::shared_ptr<const SceneAssets> loadSceneAssets(const std::string& scene_id,
                                                   const SceneCacheOptions& options);

}  // namespace smartway::nav
