#include "core/camera_rig.h"

#include <gtest/gtest.h>

#include "core/config.h"
#include "core/errors.h"

namespace smartway::core {
namespace {

TEST(CameraRig, DefaultsAreR2RHabitat) {
  const auto rig = CameraRigConfig::fromConfig(Config::empty().root().section("camera"));
  EXPECT_EQ(rig.num_views, 12);
  EXPECT_DOUBLE_EQ(rig.camera_height_m, 1.25);
  EXPECT_EQ(rig.rgb.width, 224);
  EXPECT_EQ(rig.depth.width, 256);
  EXPECT_DOUBLE_EQ(rig.viewBearingDeg(3), 90.0);
  EXPECT_DOUBLE_EQ(rig.rgb.focalPx(), 112.0);  // 224 / (2 tan 45)
}

TEST(CameraRig, HabitatPresetMatchesDefaults) {
  const auto cfg = Config::fromFile("configs/camera/r2r_habitat.yaml");
  const auto rig = CameraRigConfig::fromConfig(cfg.root());
  cfg.checkAllKeysUsed();
  EXPECT_EQ(rig.depth.height, 256);
  EXPECT_DOUBLE_EQ(rig.depth.max_depth_m, 10.0);
  EXPECT_TRUE(rig.depth.normalize);
}

TEST(CameraRig, TurtlebotPreset) {
  const auto cfg = Config::fromFile("configs/camera/turtlebot4_oakd_pro.yaml");
  const auto rig = CameraRigConfig::fromConfig(cfg.root());
  cfg.checkAllKeysUsed();
  EXPECT_DOUBLE_EQ(rig.camera_height_m, 0.70);
  EXPECT_DOUBLE_EQ(rig.rgb.hfov_deg, 66);
  EXPECT_DOUBLE_EQ(rig.depth.hfov_deg, 80);
  EXPECT_NEAR(rig.rgb.vfovDeg(), 54.0, 0.2);  // IMX378 VFOV from the aspect ratio
}

TEST(CameraRig, DepthEncoding) {
  DepthSpec d;
  EXPECT_FLOAT_EQ(d.encode(2.5f), 0.25f);
  EXPECT_FLOAT_EQ(d.encode(25.f), 1.0f);
  EXPECT_FLOAT_EQ(d.encode(std::numeric_limits<float>::infinity()), 1.0f);
  EXPECT_FLOAT_EQ(d.decode(0.25f), 2.5f);
  d.normalize = false;
  EXPECT_FLOAT_EQ(d.encode(2.5f), 2.5f);
}

TEST(CameraRig, MaxDepthBelowMinIsAnError) {
  const auto cfg = Config::fromString("depth: {min_depth_m: 3, max_depth_m: 2}", "rig.yaml");
  try {
    CameraRigConfig::fromConfig(cfg.root());
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("depth.max_depth_m"), std::string::npos) << e.what();
  }
}

TEST(CameraRig, HfovOutOfRangeIsAnError) {
  const auto cfg = Config::fromString("rgb: {hfov_deg: 0}", "rig.yaml");
  EXPECT_THROW(CameraRigConfig::fromConfig(cfg.root()), ConfigError);
}

TEST(CameraRig, JsonRoundTripAndEquality) {
  const auto habitat =
      CameraRigConfig::fromConfig(Config::fromFile("configs/camera/r2r_habitat.yaml").root());
  const auto turtle = CameraRigConfig::fromConfig(
      Config::fromFile("configs/camera/turtlebot4_oakd_pro.yaml").root());
  EXPECT_EQ(CameraRigConfig::fromJson(turtle.toJson()), turtle);
  EXPECT_EQ(CameraRigConfig::fromJson(turtle.toJson()).name, turtle.name);
  EXPECT_NE(habitat, turtle);
  auto renamed = habitat;
  renamed.name = "my_copy";
  EXPECT_EQ(renamed, habitat);  // same sensors
  auto wider = habitat;
  wider.depth.hfov_deg = 100;
  EXPECT_NE(wider, habitat);
  EXPECT_THROW(CameraRigConfig::fromJson("{\"name\": 3}"), InputError);
  EXPECT_THROW(CameraRigConfig::fromJson("not json"), InputError);
  try {
    auto j = habitat.toJson();
    j.replace(j.find("\"height\""), 8, "\"heigth\"");
    CameraRigConfig::fromJson(j);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("depth.height"), std::string::npos)
        << e.what();  // keys are sorted: depth first
  }
}

}  // namespace
}  // namespace smartway::core
