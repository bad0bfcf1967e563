#include "sim/renderer.h"

#include <gtest/gtest.h>

#include "sim/fixtures.h"

namespace smartway::sim {
namespace {
using core::CameraSpec;
using core::DepthSpec;

// A wall facing +z whose front face is at z = -2, seen from the origin.
Scene planeAtTwoMetres() {
  Scene s;
  fixtures::addBoxObject(s, "wall_0", {-50.f, -50.f, -2.1f}, {50.f, 50.f, -2.f});
  return s;
}

TEST(Renderer, PlaneDepthIsExactAtCentreAndOffAxis) {
  const Scene scene = planeAtTwoMetres();
  const Renderer renderer(scene, {1});
  DepthSpec spec;
  spec.width = spec.height = 64;
  const auto depth = renderer.renderDepth({{0, 0, 0}, 0.0}, spec);
  EXPECT_NEAR(depth.at(32, 32), 2.0f, 1e-5);
  // z-depth, not ray length: the corner ray is ~1.7x longer but reads the same.
  EXPECT_NEAR(depth.at(0, 0), 2.0f, 1e-5);
  EXPECT_NEAR(depth.at(63, 10), 2.0f, 1e-5);
}

TEST(Renderer, MissesAndFarHitsClipToMaxDepth) {
  const Scene scene = planeAtTwoMetres();
  const Renderer renderer(scene, {1});
  DepthSpec spec;
  spec.width = spec.height = 16;
  spec.max_depth_m = 1.5;
  EXPECT_FLOAT_EQ(renderer.renderDepth({{0, 0, 0}, 0.0}, spec).at(8, 8), 1.5f);
  // Facing away (yaw pi faces +z) nothing is hit.
  spec.max_depth_m = 10;
  EXPECT_FLOAT_EQ(renderer.renderDepth({{0, 0, 0}, core::kPi}, spec).at(8, 8), 10.f);
  core::ImageF32 d = renderer.renderDepth({{0, 0, 0}, 0.0}, spec);
  encodeDepth(d, spec);
  EXPECT_NEAR(d.at(8, 8), 0.2f, 1e-6);
}

TEST(Renderer, RgbShowsTheSurfaceColour) {
  const Scene scene = planeAtTwoMetres();
  const Renderer renderer(scene, {1});
  const auto rgb = renderer.renderRgb({{0, 0, 0}, 0.0}, CameraSpec{32, 32, 90});
  // Red box (0.8, 0.2, 0.2) lit head-on: full brightness at the centre.
  EXPECT_NEAR(rgb.at(16, 16, 0), 204, 3);
  EXPECT_NEAR(rgb.at(16, 16, 1), 51, 3);
  const auto back = renderer.renderRgb({{0, 0, 0}, core::kPi}, CameraSpec{8, 8, 90});
  EXPECT_EQ(back.at(4, 4, 0), 0);
}

TEST(Renderer, ObjectNinetyDegreesRightAppearsInViewThree) {
  Scene scene = fixtures::floorScene(20.f);
  const int chair =
      fixtures::addBoxObject(scene, "chair_0", {2.5f, 0.f, -0.5f}, {3.5f, 2.5f, 0.5f});
  const Renderer renderer(scene, {2});
  core::CameraRigConfig rig;
  rig.rgb = {32, 32, 90};
  rig.depth.width = rig.depth.height = 32;
  // Agent at the origin facing -Z (yaw 0): +X is 90 deg to its right.
  const auto pano = renderer.renderPanorama({0, 0, 0}, 0.0, rig);
  ASSERT_EQ(pano.depth.size(), 12u);
  EXPECT_NEAR(pano.depth[3].at(16, 16), 2.5f, 1e-4);  // the chair's face at x = 2.5
  for (int k : {0, 6, 9}) EXPECT_GT(pano.depth[k].at(16, 16), 5.f) << "view " << k;
  // The semantic image of view 3 names the chair.
  const auto sem = renderer.renderSemantic({{0, 1.25f, 0}, pano.view_yaws[3]}, rig.rgb);
  EXPECT_EQ(sem.instance.at(16, 16), chair + 1);
  EXPECT_EQ(categoryNames()[sem.category.at(16, 16)], "chair");
  // Turning the agent left by 90 deg (yaw + pi/2) brings the chair to view 6 (behind).
  const auto turned = renderer.renderPanorama({0, 0, 0}, core::kPi / 2, rig, false, true);
  EXPECT_NEAR(turned.depth[6].at(16, 16), 2.5f, 1e-4);
}

TEST(Renderer, PanoramaMatchesSingleViews) {
  Scene scene = fixtures::wallScene();
  const Renderer renderer(scene, {2});
  core::CameraRigConfig rig;
  rig.rgb = {24, 24, 90};
  rig.depth.width = rig.depth.height = 20;
  const Vec3 agent{1.f, 0.f, 2.f};
  const auto pano = renderer.renderPanorama(agent, 0.3, rig);
  for (int k = 0; k < 12; ++k) {
    const CameraPose pose{{1.f, 1.25f, 2.f}, 0.3 - core::degToRad(30.0 * k)};
    EXPECT_EQ(pano.rgb[k].data, renderer.renderRgb(pose, rig.rgb).data) << "view " << k;
    EXPECT_EQ(pano.depth[k].data, renderer.renderDepth(pose, rig.depth).data) << "view " << k;
  }
}

TEST(Renderer, TexturedFloorShowsTheTexture) {
  Scene s;
  core::ImageU8 tex(2, 2, 3);
  tex.at(0, 0, 0) = 255;  // a red texel among black ones
  tex.at(0, 1, 0) = 255;
  s.textures.push_back(tex);
  const int mat = s.addMaterial({"floor", {1.f, 1.f, 1.f}, 0});
  s.addObject({"floor_0", "floor", 1, ""}, {{-5, 0, -5}, {5, 0, -5}, {5, 0, 5}, {-5, 0, 5}},
              {{0, 2, 1}, {0, 3, 2}}, mat, {{0.f, 0.f}, {10.f, 0.f}, {10.f, 10.f}, {0.f, 10.f}});
  const Renderer renderer(s, {1});
  const auto rgb = renderer.renderRgb({{0.3f, 1.f, 0.3f}, 0.0}, CameraSpec{64, 64, 90});
  int red = 0, dark = 0;
  for (int y = 40; y < 64; ++y)
    for (int x = 0; x < 64; ++x) (rgb.at(x, y, 0) > 60 ? red : dark) += 1;
  EXPECT_GT(red, 100);
  EXPECT_GT(dark, 100);
}

}  // namespace
}  // namespace smartway::sim
