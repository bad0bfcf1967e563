#include "nav/episode.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/errors.h"
#include "testing/support.h"

namespace smartway::nav {
namespace {
namespace fs = std::filesystem;

const char* kEpisodes = "r2r_ce/val_unseen/OpenNav_R2R-CE_100_bertidx.json.gz";
const char* kGt = "r2r_ce/val_unseen/val_unseen_gt.json.gz";

TEST(Episode, TheOpenNavHundredParseWithTheirGroundTruth) {
  SMARTWAY_REQUIRE_SHARED(file, kEpisodes);
  SMARTWAY_REQUIRE_SHARED(gt, kGt);
  const auto episodes = loadEpisodes(file, gt);
  ASSERT_EQ(episodes.size(), 100u);
  const Episode& e = episodes.front();  // spot checks against the file's first episode
  EXPECT_EQ(e.id, "7");
  EXPECT_EQ(e.trajectory_id, 42);
  EXPECT_EQ(e.scene_id, "mp3d/x8F5xyUWy9e/x8F5xyUWy9e.glb");
  EXPECT_NEAR(e.start_position.x, -0.944907, 1e-5);
  EXPECT_NEAR(e.start_position.z, 5.948920, 1e-5);
  EXPECT_NEAR(e.start_rotation[1], 0.9857222714611324, 1e-12);
  EXPECT_NEAR(e.start_yaw, 2.0 * std::atan2(0.9857222714611324, -0.168379344177086), 1e-12);
  EXPECT_NEAR(e.geodesic_distance, 10.452263832092285, 1e-9);
  EXPECT_NEAR(e.goal.z, -4.339750, 1e-5);
  EXPECT_EQ(e.goal_radius, 3.0);
  ASSERT_EQ(e.reference_path.size(), 6u);
  EXPECT_NEAR(e.reference_path[3].y, 0.103010, 1e-5);
  EXPECT_EQ(e.instruction.rfind("Go straight past the pool.", 0), 0u);
  for (const auto& ep : episodes) {
    EXPECT_GE(ep.gt_locations.size(), 2u) << ep.id;
    // The dense locations run from the start to the goal.
    EXPECT_LT((ep.gt_locations.front() - ep.start_position).norm(), 0.5f) << ep.id;
    EXPECT_LT((ep.gt_locations.back() - ep.goal).norm(), 0.5f) << ep.id;
    EXPECT_GT(ep.gt_forward_steps, 0) << ep.id;
    EXPECT_FALSE(ep.instruction.empty()) << ep.id;
  }
}

TEST(Episode, WriteReadRoundTripAndSubsets) {
  smartway::testing::TempDir dir;
  std::vector<Episode> eps(5);
  for (int i = 0; i < 5; ++i) {
    eps[i].id = std::to_string(10 + i);
    eps[i].scene_id = "house_000001";
    eps[i].start_position = {float(i), 0.f, 1.f};
    eps[i].start_rotation = {0, std::sin(0.25), 0, std::cos(0.25)};
    eps[i].goal = {2.f, 0.f, float(-i)};
    eps[i].reference_path = {eps[i].start_position, eps[i].goal};
    eps[i].gt_locations = eps[i].reference_path;
    eps[i].instruction = "Walk to the sofa " + std::to_string(i) + ".";
  }
  writeEpisodes(eps, dir / "val.json.gz", dir / "val_gt.json.gz");
  const auto back = loadEpisodes(dir / "val.json.gz", dir / "val_gt.json.gz");
  ASSERT_EQ(back.size(), 5u);
  EXPECT_EQ(back[3].id, "13");
  EXPECT_NEAR(back[3].start_yaw, 0.5, 1e-9);
  EXPECT_EQ(back[4].instruction, "Walk to the sofa 4.");
  EXPECT_EQ(back[2].gt_locations.size(), 2u);
  smartway::testing::writeText(dir / "ids.txt", "# the subset\n14\n11\n");
  EpisodeSubset s;
  s.ids_file = dir / "ids.txt";
  const auto picked = selectEpisodes(back, s);
  ASSERT_EQ(picked.size(), 2u);
  EXPECT_EQ(picked[0].id, "11");                                  // file order
  EXPECT_EQ(selectEpisodes(back, parseShard("1/2")).size(), 2u);  // 11, 13
  EpisodeSubset limited;
  limited.limit = 3;
  EXPECT_EQ(selectEpisodes(back, limited).size(), 3u);
  smartway::testing::writeText(dir / "bad_ids.txt", "11\n99\n");
  s.ids_file = dir / "bad_ids.txt";
  try {
    selectEpisodes(back, s);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("99"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parseShard("2/2"), core::InputError);
  EXPECT_THROW(parseShard("a/2"), core::InputError);
  EXPECT_THROW(parseShard("1"), core::InputError);
}

TEST(Episode, BadFilesNameTheFileAndTheEpisode) {
  smartway::testing::TempDir dir;
  std::vector<Episode> eps(2);
  eps[0].id = "1";
  eps[1].id = "2";
  eps[0].scene_id = eps[1].scene_id = "s";
  writeEpisodes(eps, dir / "ok.json.gz", dir / "ok_gt.json.gz");
  // Truncated gzip.
  const auto bytes = [&] {
    std::ifstream in(dir / "ok.json.gz", std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  smartway::testing::writeText(dir / "cut.json.gz", bytes.substr(0, bytes.size() / 2));
  try {
    loadEpisodes(dir / "cut.json.gz");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.json.gz"), std::string::npos) << e.what();
  }
  smartway::testing::writeText(
      dir / "bad.json",
      R"({"episodes": [{"episode_id": 5, "scene_id": "s", "start_position": [1, 2],
                                   "start_rotation": [0, 0, 0, 1], "goals": [{"position": [0, 0, 0]}],
                                   "instruction": {"instruction_text": "x"}}]})");
  try {
    loadEpisodes(dir / "bad.json");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("episode 5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("start_position"), std::string::npos) << e.what();
  }
  smartway::testing::writeText(dir / "gt_missing.json", R"({"1": {"locations": [[0, 0, 0]]}})");
  EXPECT_THROW(loadEpisodes(dir / "ok.json.gz", dir / "gt_missing.json"), core::InputError);
  EXPECT_THROW(loadEpisodes(dir / "missing.json.gz"), core::InputError);
}

TEST(Episode, ScenePathsResolveInsideScenesDir) {
  smartway::testing::TempDir dir;
  smartway::testing::writeText(dir / "mp3d/abc/abc.glb", "x");
  smartway::testing::writeText(dir / "xyz/xyz.glb", "x");
  smartway::testing::writeText(dir / "house_000003.glb", "x");
  EXPECT_EQ(resolveScenePath("mp3d/abc/abc.glb", dir.path()), dir / "mp3d/abc/abc.glb");
  EXPECT_EQ(resolveScenePath("mp3d/xyz/xyz.glb", dir.path()),
            dir / "xyz/xyz.glb");  // <scan>/<scan>.glb
  EXPECT_EQ(resolveScenePath("house_000003", dir.path()), dir / "house_000003.glb");
  EXPECT_THROW(resolveScenePath("mp3d/none/none.glb", dir.path()), core::InputError);
  EXPECT_THROW(resolveScenePath("../etc/passwd", dir.path()), core::InputError);
  EXPECT_THROW(resolveScenePath("/etc/passwd", dir.path()), core::InputError);
  // The id alone: a mesh that is not there yet is no fault of the episode file.
  EXPECT_NO_THROW(checkSceneId("mp3d/none/none.glb"));
  EXPECT_THROW(checkSceneId("mp3d/../../etc.glb"), core::InputError);
  EXPECT_THROW(checkSceneId(""), core::InputError);
}

}  // namespace
}  // namespace smartway::nav
