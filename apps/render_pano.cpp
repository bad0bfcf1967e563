// render_pano: renders the 12-view panorama of a camera rig at one pose.
//   render_pano --scene simple_room.glb --up-axis z --position 2,0.15,1 --heading 0 --out DIR
// writes DIR/rgb_00.png ... rgb_11.png, DIR/depth_00.png ... depth_11.png (16-bit millimetres,
// z-depth) and DIR/strip.png (the 12 RGB views side by side, view 0 = forward on the left,
// then clockwise). --position is the agent's base; it is snapped to the navmesh unless
// --no-snap is given, and a point off the navmesh is an error (exit 2).
#include <spdlog/spdlog.h>

#include <cstdio>
#include <sstream>

#include "core/camera_rig.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/image.h"
#include "core/run.h"
#include "sim/navmesh.h"
#include "sim/renderer.h"
#include "sim/scene.h"

using namespace smartway;

namespace {
core::Vec3 parsePosition(const std::string& text) {
  std::stringstream ss(text);
  std::vector<float> v;
  for (std::string part; std::getline(ss, part, ',');) {
    size_t used = 0;
    try {
      v.push_back(std::stof(part, &used));
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != part.size())
      throw core::InputError("--position must be x,y,z in metres, got '" + text + "'");
  }
  if (v.size() != 3)
    throw core::InputError("--position must be x,y,z in metres, got '" + text + "'");
  return {v[0], v[1], v[2]};
}
}  // namespace

int main(int argc, char** argv) {
  std::string scene_path, position_text, up_axis = "y";
  double heading_deg = 0.0;
  bool no_snap = false;
  return core::runApp(
      "render_pano", "Render a 12-view RGB-D panorama", argc, argv,
      [&](core::AppFlags& flags) {
        flags.option("--scene", scene_path, "Scene mesh (.glb/.gltf/.obj/.ply)").required();
        flags.option("--position", position_text, "Agent base position x,y,z (world, Y up)")
            .required();
        flags.option("--heading", heading_deg,
                     "Agent yaw in degrees (habitat: CCW from above, 0 faces -Z)");
        flags.option("--up-axis", up_axis, "Up axis of the file: y or z (MP3D, simple_room.glb)");
        flags.flag("--no-snap", no_snap, "Render at the exact position without a navmesh");
      },
      [&](core::Run& run) {
        if (!run.hasOutDir()) throw core::InputError("render_pano needs --out DIR");
        const auto rig = core::CameraRigConfig::fromConfig(run.root().section("camera"));
        const auto nav_cfg = sim::NavMeshConfig::fromConfig(run.root().section("navmesh"));
        run.finishConfig();
        core::Vec3 position = parsePosition(position_text);
        const sim::Scene scene = sim::loadScene(scene_path, {sim::parseUpAxis(up_axis), 1.0});
        if (!no_snap) {
          const auto navmesh = sim::NavMesh::build(scene, nav_cfg);
          const auto snapped = navmesh.snap(position);
          if (!snapped || (*snapped - position).horizontalNorm() > 0.5f)
            throw core::InputError("--position " + position_text +
                                   " is off the navmesh (use --no-snap to force)");
          position = *snapped;
        }
        const sim::Renderer renderer(scene, {run.threads()});
        const auto pano = renderer.renderPanorama(position, core::degToRad(heading_deg), rig);
        for (int k = 0; k < rig.num_views; ++k) {
          char name[32];
          std::snprintf(name, sizeof name, "rgb_%02d.png", k);
          core::writePng(run.outDir() / name, pano.rgb[k]);
          std::snprintf(name, sizeof name, "depth_%02d.png", k);
          core::writeDepthPng16(run.outDir() / name, pano.depth[k]);
        }
        core::writePng(run.outDir() / "strip.png", core::hconcat(pano.rgb));
        spdlog::info("rendered {} views at ({:.2f}, {:.2f}, {:.2f}) heading {} deg into {}",
                     rig.num_views, position.x, position.y, position.z, heading_deg,
                     run.outDir().string());
        return 0;
      });
}
