// gen_scenes and render_pano, end to end through their binaries.
#include <gtest/gtest.h>

#include "core/image.h"
#include "testing/support.h"

namespace smartway::sim {
namespace {
namespace fs = std::filesystem;
using smartway::testing::runCommand;

std::string bin(const std::string& name) { return (smartway::testing::binDir() / name).string(); }

TEST(Apps, GenScenesWritesGlbJsonNavmeshAndResumes) {
  smartway::testing::TempDir dir;
  const std::string cmd = bin("gen_scenes") + " --count 2 --seed 9 --out " + dir.path().string();
  auto r = runCommand(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* ext : {".glb", ".json", ".navmesh"}) {
    EXPECT_TRUE(fs::exists(dir / (std::string("house_000009") + ext))) << ext;
    EXPECT_TRUE(fs::exists(dir / (std::string("house_000010") + ext))) << ext;
  }
  const auto stamp = fs::last_write_time(dir / "house_000009.glb");
  r = runCommand(cmd);  // a second run keeps the finished houses
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(fs::last_write_time(dir / "house_000009.glb"), stamp);
}

TEST(Apps, RenderPanoOnSimpleRoom) {
  SMARTWAY_REQUIRE_SHARED(scene, "scenes/habitat_test_assets/simple_room.glb");
  smartway::testing::TempDir dir;
  const auto r =
      runCommand(bin("render_pano") + " --scene " + scene.string() +
                 " --up-axis z --position=3,0.15,3 --heading 30 --out " + dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (int k = 0; k < 12; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "depth_%02d.png", k);
    const auto depth = core::readDepthPng16(dir / name);
    EXPECT_EQ(depth.width, 256);
    std::snprintf(name, sizeof name, "rgb_%02d.png", k);
    EXPECT_EQ(core::readRgb(dir / name).width, 224);
  }
  const auto strip = core::readRgb(dir / "strip.png");
  EXPECT_EQ(strip.width, 12 * 224);
  // Looking down at the floor from 1.25 m: the bottom rows of every view hit the slab.
  const auto d0 = core::readDepthPng16(dir / "depth_00.png");
  EXPECT_LT(d0.at(128, 255), 2.0f);
}

TEST(Apps, RenderPanoBadInputExitsTwo) {
  SMARTWAY_REQUIRE_SHARED(scene, "scenes/habitat_test_assets/simple_room.glb");
  smartway::testing::TempDir dir;
  const std::string out = " --out " + dir.path().string();
  auto r = runCommand(bin("render_pano") + " --scene /nonexistent.glb --position=0,0,0" + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("not found"), std::string::npos) << r.output;
  r = runCommand(bin("render_pano") + " --scene " + scene.string() +
                 " --up-axis z --position=40,0,40" + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("off the navmesh"), std::string::npos) << r.output;
  r = runCommand(bin("render_pano") + " --scene " + scene.string() + " --position=1,2" + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = runCommand(bin("render_pano") + " --scene " + scene.string() +
                 " --up-axis w --position=1,2,3" + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

TEST(Apps, SmokeConfigsRun) {
  smartway::testing::TempDir dir;
  auto r =
      runCommand(bin("gen_scenes") + " --config configs/smoke/gen_scenes.yaml --count 1 --out " +
                 (dir / "houses").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = runCommand(bin("render_pano") + " --config configs/smoke/render_pano.yaml --scene " +
                 (dir / "houses/house_000000.glb").string() + " --position=0,0,0 --no-snap --out " +
                 (dir / "pano").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(core::readRgb(dir / "pano/strip.png").width, 12 * 32);
}

}  // namespace
}  // namespace smartway::sim
