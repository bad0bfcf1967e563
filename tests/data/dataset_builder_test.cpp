#include "data/dataset_builder.h"

#include <gtest/gtest.h>

#include <set>

#include "core/config.h"
#include "data/waypoint_store.h"
#include "sim/navmesh.h"
#include "testing/support.h"

namespace smartway::data {
namespace {
namespace fs = std::filesystem;

DatasetConfig smallConfig() {
  const auto cfg = core::Config::fromFile("configs/smoke/build_waypoint_data.yaml");
  return DatasetConfig::fromConfig(cfg.root());
}

TEST(DatasetBuilder, BuildsSplitsAndResumes) {
  smartway::testing::TempDir dir;
  const DatasetConfig config = smallConfig();
  const DatasetStats first = buildWaypointDataset(config, dir.path(), 2);
  EXPECT_EQ(first.scenes, 2);
  EXPECT_GT(first.kept, 0);
  for (const auto& split : {"train", "val_seen", "val_unseen"})
    EXPECT_TRUE(fs::exists(dir / (std::string(split) + ".h5")));
  const WaypointReader train(dir / "train.h5"), unseen(dir / "val_unseen.h5");
  EXPECT_GT(train.size() + unseen.size(), 0);
  // Scenes are disjoint across train and val_unseen.
  std::set<std::string> train_scenes;
  for (int64_t i = 0; i < train.size(); ++i) train_scenes.insert(train.read(i, false).scene_id);
  for (int64_t i = 0; i < unseen.size(); ++i)
    EXPECT_FALSE(train_scenes.count(unseen.read(i, false).scene_id));
  // Every stored sample satisfies obstacle-first and keeps its neighbours.
  for (int64_t i = 0; i < train.size(); ++i) {
    const auto s = train.read(i, false);
    float peak = 0;
    for (int c = 0; c < kCells; ++c) {
      if (s.obstacle[c]) EXPECT_EQ(s.target[c], 0.f);
      peak = std::max(peak, s.target[c]);
    }
    EXPECT_GE(peak, 7.5f);
    EXPECT_FALSE(s.neighbours.empty());
  }
  // The scene, navmesh and graph of each house are kept for the later stages.
  EXPECT_TRUE(fs::exists(dir / "scenes/house_000001.glb"));
  EXPECT_TRUE(fs::exists(dir / "graphs/house_000001.json"));
  // A second run resumes: nothing rebuilt, the same samples.
  const auto stamp = fs::last_write_time(dir / "shards/train/house_000001.h5");
  const DatasetStats second = buildWaypointDataset(config, dir.path(), 2);
  EXPECT_EQ(second.scenes, 0);
  EXPECT_EQ(second.scenes_skipped, 2);
  EXPECT_EQ(fs::last_write_time(dir / "shards/train/house_000001.h5"), stamp);
  EXPECT_EQ(WaypointReader(dir / "train.h5").size(), train.size());
}

TEST(DatasetBuilder, ExternalSceneWithItsGraph) {
  SMARTWAY_REQUIRE_SHARED(scene, "scenes/habitat_test_assets/simple_room.glb");
  smartway::testing::TempDir dir;
  // A hand-made graph around the box: two points on each side, one diagonal.
  smartway::testing::writeText(dir / "graph.json", R"({"simple_room": {"nodes": {
      "a": [-3.0, 0.35, -3.0], "b": [-1.0, 0.35, -3.0], "c": [-3.0, 0.35, -1.0]},
      "edges": {"0": {"nodes": ["a", "b"]}, "1": {"nodes": ["a", "c"]}}}})");
  const auto cfg = core::Config::fromString(
      "camera: {rgb: {width: 16, height: 16}, depth: {width: 16, height: 16}}\n"
      "procedural: {}\n"
      "scenes:\n  simple_room: {path: " +
      scene.string() + ", up_axis: z, split: val_unseen, graph: " + (dir / "graph.json").string() +
      "}\n");
  const DatasetConfig config = DatasetConfig::fromConfig(cfg.root());
  cfg.checkAllKeysUsed();
  const DatasetStats stats = buildWaypointDataset(config, dir / "out", 1);
  EXPECT_EQ(stats.viewpoints, 3);
  EXPECT_TRUE(fs::exists(dir / "out/val_unseen.h5"));
  // A resume must keep the navmesh the targets were made on; a procedural house's is its seed's.
  const auto files = datasetResultSettings(config).content_files;
  EXPECT_EQ(
      files,
      (std::map<std::string, fs::path>{{"navmesh of simple_room", sim::navMeshFileOf(scene)}}));
  EXPECT_TRUE(datasetResultSettings(smallConfig()).content_files.empty());
  // A corrupt navmesh beside a listed scene is refused before the first scene is built.
  fs::copy_file(scene, dir / "simple_room.glb");
  smartway::testing::writeText(dir / "simple_room.navmesh", "not a navmesh");
  const auto corrupt = core::Config::fromString(
      "camera: {rgb: {width: 16, height: 16}, depth: {width: 16, height: 16}}\n"
      "procedural: {}\n"
      "scenes:\n  simple_room: {path: " +
      (dir / "simple_room.glb").string() +
      ", up_axis: z, split: val_unseen, graph: " + (dir / "graph.json").string() + "}\n");
  try {
    buildWaypointDataset(DatasetConfig::fromConfig(corrupt.root()), dir / "corrupt", 1);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the navmesh of scene simple_room"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "corrupt/shards"));
}

}  // namespace
}  // namespace smartway::data
