#include "nav/scene_assets.h"

#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "core/json_io.h"
#include "nav/episode.h"

namespace smartway::nav {
namespace fs = std::filesystem;

const SceneRoom* SceneAssets::roomAt(const core::Vec3& p) const {
  for (const auto& r : rooms)
    if (r.contains(p)) return &r;
  return nullptr;
}

namespace {
core::Vec3 vec3(const nlohmann::json& j) {
  return {j.at(0).get<float>(), j.at(1).get<float>(), j.at(2).get<float>()};
}

void readSidecar(const fs::path& path, SceneAssets& a) {
  const auto j = core::readJson(path);
  try {
    for (const auto& r : j.value("rooms", nlohmann::json::array()))
      a.rooms.push_back({r.at("name"), r.at("type"), r.at("min").at(0), r.at("min").at(1),
                         r.at("max").at(0), r.at("max").at(1)});
    for (const auto& o : j.value("objects", nlohmann::json::array())) {
      const std::string category = o.at("category");
      // The building itself is no landmark: nobody says "stop next to the ceiling".
      if (sim::isStructureCategory(category)) continue;
      a.objects.push_back(
          {o.at("name"), category, o.at("room"), vec3(o.at("min")), vec3(o.at("max"))});
    }
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError("house sidecar " + path.string() + " is malformed: " + e.what());
  }
}
}  // namespace

SceneFiles resolveSceneFiles(const std::vector<Episode>& episodes, const fs::path& scenes_dir) {
  SceneFiles files;
  for (const auto& e : episodes) {
    if (files.navmesh.count(e.scene_id) || files.missing.count(e.scene_id)) continue;
    checkSceneId(e.scene_id);  // an id that leaves scenes_dir fails the run, not its episodes
    try {
      files.navmesh[e.scene_id] = sim::navMeshFileOf(resolveScenePath(e.scene_id, scenes_dir));
    } catch (const core::InputError& err) {
      files.missing[e.scene_id] = err.what();
    }
  }
  return files;
}

std::shared_ptr<const SceneAssets> loadSceneAssets(const std::string& scene_id,
                                                   const SceneCacheOptions& o) {
  auto a = std::make_shared<SceneAssets>();
  a->scene_id = scene_id;
  a->mesh_path = resolveScenePath(scene_id, o.scenes_dir);
  a->scene = sim::loadScene(a->mesh_path, {o.up_axis, 1.0});
  a->navmesh = std::make_unique<sim::NavMesh>(sim::sceneNavMesh(a->scene, a->mesh_path, o.navmesh));
  sim::RendererOptions ro;
  ro.threads = o.render_threads;
  a->renderer = std::make_unique<sim::Renderer>(a->scene, ro);
  const fs::path sidecar = fs::path(a->mesh_path).replace_extension(".json");
  if (fs::exists(sidecar)) readSidecar(sidecar, *a);
  const fs::path graph = fs::path(a->mesh_path).replace_extension(".graph.json");
  if (fs::exists(graph)) {
    auto graphs = data::readNavGraphs(graph);
    if (!graphs.empty()) a->graph = graphs.begin()->second;
  }
  spdlog::debug("scene {}: {} triangles, navmesh {:.1f} m^2, {} rooms, {} objects{}", scene_id,
                a->scene.triangleCount(), a->navmesh->area(), a->rooms.size(), a->objects.size(),
                a->graph ? ", graph" : "");
  return a;
}

SceneCache::SceneCache(SceneCacheOptions options) : options_(std::move(options)) {}

std::shared_ptr<const SceneAssets> SceneCache::get(const std::string& scene_id) {
  std::shared_ptr<std::once_flag> once;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = loaded_.find(scene_id);
    if (it != loaded_.end()) return it->second;
    auto& flag = once_[scene_id];
    if (!flag) flag = std::make_shared<std::once_flag>();
    once = flag;
  }
  // Other scenes load in parallel; the same scene loads once.
  std::shared_ptr<const SceneAssets> loaded_here;
  try {
    std::call_once(*once, [&] {
      {  // a failed load leaves the flag unset: every later get comes here
        std::lock_guard<std::mutex> lock(mutex_);
        if (auto failed = failed_.find(scene_id); failed != failed_.end())
          throw core::InputError(failed->second);
      }
      loaded_here = loadSceneAssets(scene_id, options_);
      std::lock_guard<std::mutex> lock(mutex_);
      loaded_[scene_id] = loaded_here;
    });
  } catch (const core::InputError& e) {  // the file will not mend itself within the run
    std::lock_guard<std::mutex> lock(mutex_);
    failed_[scene_id] = e.what();
    throw;
  }
  if (loaded_here) return loaded_here;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = loaded_.find(scene_id); it != loaded_.end()) return it->second;
  }
  return get(scene_id);  // released between another thread's load and this lookup: load again
}

void SceneCache::release(const std::string& scene_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  loaded_.erase(scene_id);
  failed_.erase(scene_id);
  once_.erase(scene_id);  // a get in flight keeps its own flag
}

}  // namespace smartway::nav
