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

// Every pixel of an oblique view, against Lambert's rule computed here from the pinhole model: a
// lane put on the wrong pixel, a partial packet (30 is no multiple of 4) or lighting off by more
// than rounding would show.
TEST(Renderer, RgbFollowsLambertAtEveryPixel) {
  const Scene scene = planeAtTwoMetres();  // red (0.8, 0.2, 0.2), normal +z
  const RendererOptions options{1};
  const Renderer renderer(scene, options);
  const CameraSpec spec{30, 30, 100};
  const auto rgb = renderer.renderRgb({{0, 0, 0}, 0.0}, spec);
  const double f = spec.focalPx();
  int off = 0;
  for (int y = 0; y < spec.height; ++y)
    for (int x = 0; x < spec.width; ++x) {
      const double dx = (x + 0.5 - spec.cx()) / f, dy = (y + 0.5 - spec.cy()) / f;
      const double cosine = 1.0 / std::sqrt(dx * dx + dy * dy + 1.0);
      const double light = options.ambient + (1.0 - options.ambient) * cosine;
      const int red = static_cast<int>(0.8 * light * 255.0 + 0.5);
      const int green = static_cast<int>(0.2 * light * 255.0 + 0.5);
      off += std::abs(rgb.at(x, y, 0) - red) > 1 || std::abs(rgb.at(x, y, 1) - green) > 1 ||
             rgb.at(x, y, 2) != rgb.at(x, y, 1);
    }
  EXPECT_EQ(off, 0);
}

// Per-vertex colours (as glTF COLOR_0 brings them) scale the material colour, interpolated
// across the triangle: near each corner of a white quad its vertex's colour dominates.
TEST(Renderer, VertexColoursInterpolateAcrossTheTriangle) {
  Scene s;
  const int mat = s.addMaterial({"wall", {1.f, 1.f, 1.f}, -1});
  s.addObject({"wall_0", "wall", 1, ""}, {{-1, -1, -2}, {1, -1, -2}, {1, 1, -2}, {-1, 1, -2}},
              {{0, 1, 2}, {0, 2, 3}}, mat);
  s.colors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {0, 0, 255}};
  const Renderer renderer(s, {1});
  // 90 degrees at 2 m spans x in [-2, 2]: the quad fills the middle half of the image.
  const auto rgb = renderer.renderRgb({{0, 0, 0}, 0.0}, CameraSpec{64, 64, 90});
  const auto dominant = [&](int x, int y) {
    int best = 0;
    for (int k = 1; k < 3; ++k)
      if (rgb.at(x, y, k) > rgb.at(x, y, best)) best = k;
    return best;
  };
  EXPECT_EQ(dominant(17, 46), 0);                                     // bottom left, vertex 0
  EXPECT_EQ(dominant(46, 46), 1);                                     // bottom right, vertex 1
  EXPECT_EQ(dominant(46, 17), 2);                                     // top right, vertex 2
  EXPECT_EQ(dominant(17, 17), 2);                                     // top left, vertex 3
  EXPECT_EQ(rgb.at(2, 2, 0) + rgb.at(2, 2, 1) + rgb.at(2, 2, 2), 0);  // beside the quad: a miss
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
