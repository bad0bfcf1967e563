#include "nav/scene_assets.h"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <thread>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "fixture.h"

namespace smartway::nav {
namespace {
namespace fs = std::filesystem;

// An episode written in habitat's Y-up frame on the Z-up simple_room.glb (as MP3D's are):
// its start and goal land on the floor slab, the box between them makes the path detour.
TEST(SceneAssets, ZUpSceneEpisodesLandInTheYUpFrame) {
  SMARTWAY_REQUIRE_SHARED(mesh, "scenes/habitat_test_assets/simple_room.glb");
  smartway::testing::TempDir dir;
  fs::create_directories(dir / "mp3d/simple_room");
  fs::copy_file(mesh, dir / "mp3d/simple_room/simple_room.glb");
  Episode e;
  e.id = "1";
  e.scene_id = "mp3d/simple_room/simple_room.glb";
  e.start_position = {3.f, 0.15f, 3.f};
  e.goal = {-3.f, 0.15f, -3.f};
  writeEpisodes({e}, dir / "val.json.gz", dir / "val_gt.json.gz");
  const auto loaded = loadEpisodes(dir / "val.json.gz", dir / "val_gt.json.gz").at(0);
  SceneCacheOptions so;
  so.scenes_dir = dir.path();
  so.up_axis = sim::UpAxis::Z;
  SceneCache cache(so);
  const auto scene = cache.get(loaded.scene_id);
  // The slab's top is at y = 0.146 in the Y-up world (docs/engines.md): both points are on the floor.
  const auto start = scene->navmesh->snap(loaded.start_position),
             goal = scene->navmesh->snap(loaded.goal);
  ASSERT_TRUE(start && goal);
  EXPECT_NEAR(start->y, 0.146f, 0.2f);
  EXPECT_LT((*start - loaded.start_position).horizontalNorm(), 0.05f);
  EXPECT_LT((*goal - loaded.goal).horizontalNorm(), 0.05f);
  const double geodesic = scene->navmesh->geodesicDistance(*start, *goal);
  EXPECT_TRUE(std::isfinite(geodesic));
  EXPECT_GE(geodesic, (*goal - *start).norm() - 1e-3);
  EXPECT_TRUE(scene->rooms.empty());  // no sidecar for a real scan
  EXPECT_FALSE(scene->graph.has_value());
}

// MP3D's habitat download keeps habitat-sim's <scan>.navmesh beside <scan>.glb: the scene runs on
// that navmesh, not on one built from the mesh. Here the file holds a navmesh built for a wider
// agent, so its area tells which one was used.
TEST(SceneAssets, AHabitatNavmeshBesideTheMeshIsTheSceneNavmesh) {
  SMARTWAY_REQUIRE_SHARED(mesh, "scenes/habitat_test_assets/simple_room.glb");
  smartway::testing::TempDir dir;
  fs::create_directories(dir / "mp3d/simple_room");
  fs::copy_file(mesh, dir / "mp3d/simple_room/simple_room.glb");
  const sim::Scene scene = sim::loadScene(mesh, {sim::UpAxis::Z, 1.0});
  sim::NavMeshConfig wide;
  wide.agent_radius = 0.6;
  const sim::NavMesh habitat = sim::NavMesh::build(scene, wide), built = sim::NavMesh::build(scene);
  ASSERT_LT(habitat.area(), built.area() - 1.0);
  habitat.save(dir / "ours.navmesh");
  const auto r = smartway::testing::runCommand(
      smartway::testing::python() + " tests/sim/data/habitat_navmesh.py " +
      (dir / "ours.navmesh").string() + " " +
      (dir / "mp3d/simple_room/simple_room.navmesh").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  SceneCacheOptions so;
  so.scenes_dir = dir.path();
  so.up_axis = sim::UpAxis::Z;
  SceneCache cache(so);
  const auto assets = cache.get("mp3d/simple_room/simple_room.glb");
  EXPECT_DOUBLE_EQ(assets->navmesh->area(), habitat.area());
  EXPECT_FLOAT_EQ(assets->navmesh->config().agent_radius, 0.6f);
}

// Resolved before any episode runs: each scene once, its navmesh file beside its mesh, a scene
// not under scenes_dir named with why; an id that would leave scenes_dir fails the whole file.
TEST(SceneAssets, SceneFilesNameEachSceneOnceAndTheMissingOnes) {
  const auto& w = fixture::world();
  auto episodes = w.episodes;
  episodes.push_back(episodes.front());  // a scene named twice is resolved once
  episodes.back().scene_id = "house_999999";
  const SceneFiles files = resolveSceneFiles(episodes, w.scenes());
  std::set<std::string> scenes;
  for (const auto& e : w.episodes) scenes.insert(e.scene_id);
  ASSERT_EQ(files.navmesh.size(), scenes.size());
  for (const auto& scene : scenes)
    EXPECT_EQ(files.navmesh.at(scene), w.scenes() / (scene + ".navmesh"));
  ASSERT_EQ(files.missing.size(), 1u);
  EXPECT_NE(files.missing.at("house_999999").find("house_999999.glb"), std::string::npos);
  episodes.back().scene_id = "../house_000000";
  EXPECT_THROW(resolveSceneFiles(episodes, w.scenes()), core::InputError);
}

TEST(SceneAssets, CacheLoadsEachSceneOnceAcrossThreads) {
  const auto& w = fixture::world();
  SceneCacheOptions so;
  so.scenes_dir = w.scenes();
  SceneCache cache(so);
  std::vector<std::shared_ptr<const SceneAssets>> got(6);
  std::vector<std::thread> threads;
  for (size_t i = 0; i < got.size(); ++i)
    threads.emplace_back([&, i] { got[i] = cache.get(w.episodes.front().scene_id); });
  for (auto& t : threads) t.join();
  for (const auto& g : got) EXPECT_EQ(g.get(), got[0].get());  // one object, shared
  EXPECT_FALSE(got[0]->objects.empty());
  for (const auto& o : got[0]->objects) EXPECT_NE(o.category, "wall");
  EXPECT_TRUE(got[0]->graph.has_value());
  EXPECT_THROW(cache.get("house_424242"), core::InputError);
}

// A scene that fails to load fails its other episodes at once, with the same error, rather than
// each loading it again; released, it is tried afresh.
TEST(SceneAssets, AFailedLoadIsRememberedUntilReleased) {
  const auto& w = fixture::world();
  smartway::testing::TempDir dir;
  fs::copy(w.scenes(), dir / "scenes");
  const std::string id = w.episodes.front().scene_id;
  const fs::path mesh = dir / "scenes" / (id + ".glb");
  const std::string good = core::readFile(mesh);
  smartway::testing::writeText(mesh, "glTF but not really");
  SceneCacheOptions so;
  so.scenes_dir = dir / "scenes";
  SceneCache cache(so);
  std::string first;
  try {
    cache.get(id);
  } catch (const core::InputError& e) {
    first = e.what();
  }
  ASSERT_FALSE(first.empty());
  smartway::testing::writeText(mesh, good);  // mended, but this run already knows the answer
  try {
    cache.get(id);
    ADD_FAILURE() << "loaded again";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.what(), first);
  }
  cache.release(id);
  EXPECT_EQ(cache.get(id)->scene_id, id);
}

// A released scene lives as long as someone holds it, then goes; asked again, it loads again.
// Releases racing loads from other threads always hand out a whole scene.
TEST(SceneAssets, AReleasedSceneGoesWithItsLastHolder) {
  const auto& w = fixture::world();
  SceneCacheOptions so;
  so.scenes_dir = w.scenes();
  SceneCache cache(so);
  const std::string id = w.episodes.front().scene_id;
  auto held = cache.get(id);
  const std::weak_ptr<const SceneAssets> watch = held;
  cache.release(id);
  EXPECT_FALSE(watch.expired());  // still held: still whole
  EXPECT_GT(held->navmesh->area(), 0.0);
  held.reset();
  EXPECT_TRUE(watch.expired());
  const auto again = cache.get(id);
  EXPECT_EQ(again->scene_id, id);
  EXPECT_EQ(cache.get(id).get(), again.get());  // loaded once more, then shared
  std::vector<std::thread> threads;
  std::atomic<int> whole{0};
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int k = 0; k < 3; ++k) {
        if (t == 0) cache.release(id);
        whole += cache.get(id)->navmesh->area() > 0.0;
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(whole, 12);
}

}  // namespace
}  // namespace smartway::nav
