#pragma once
// Layer sim: scenes (Assimp), rendering (Embree), navmesh (Recast/Detour), agent, procedural
// houses. Never reads datasets, runs networks or follows instructions.
//
// Renderer: CPU ray casting of a Scene with Embree 3, for pinhole cameras at any pose.
//
// Camera frame: x right, y up, looking along -z; a camera with yaw h faces the world
// direction core::forwardOfYaw(h) with no pitch or roll (habitat's panorama cameras).
// Pixel (u, v) centre casts the direction ((u + 0.5 - cx) / f, -(v + 0.5 - cy) / f, -1), so the
// hit distance t is the z-depth directly (not the ray length).
//
// RGB: base colour x texture x vertex colour, Lambert-shaded by a headlight at the camera plus
// ambient, so people and MLLMs can read the images. Depth: metres, clipped to the spec's range
// (misses read max_depth). Semantics: object instance (index + 1, 0 = nothing) and category id.
//
// Lifetime and thread safety: a Renderer keeps a reference to its Scene, which must outlive it
// and stay unchanged (keep both in one owner). Every const render call may
// run from several threads at once: the Embree scene is read-only after construction, each call
// uses its own ray contexts, and the worker pool serves one call at a time while the others
// trace on their own threads (core::ThreadPool).
#include <memory>
#include <vector>

#include "core/camera_rig.h"
#include "core/image.h"
#include "sim/scene.h"

namespace smartway::core {
class ThreadPool;
}

namespace smartway::sim {

struct CameraPose {
  Vec3 position;     ///< optical centre, world metres
  double yaw = 0.0;  ///< radians, habitat yaw (CCW from above, 0 faces -Z)
};

struct RendererOptions {
  int threads = 0;        ///< worker threads, 0 = all cores
  float ambient = 0.35f;  ///< share of light that does not depend on the surface angle, [0, 1]
};

struct SemanticImage {
  core::ImageI32 instance;  ///< object index + 1, 0 where the ray hit nothing
  core::ImageI32 category;  ///< category id (sim::categoryNames), 0 = unknown / nothing
};

struct Panorama {
  std::vector<core::ImageU8> rgb;     ///< one per view, RGB
  std::vector<core::ImageF32> depth;  ///< one per view, metric z-depth (see encodeDepth)
  std::vector<double> view_yaws;      ///< world yaw of each view
};

class Renderer {
 public:
  explicit Renderer(const Scene& scene, RendererOptions options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  core::ImageU8 renderRgb(const CameraPose& pose, const core::CameraSpec& camera) const;
  core::ImageF32 renderDepth(const CameraPose& pose, const core::DepthSpec& camera) const;
  SemanticImage renderSemantic(const CameraPose& pose, const core::CameraSpec& camera) const;

  /// The rig's views around an agent standing at `agent_position` (its base, on the floor)
  /// with `agent_yaw`: view k faces k * 360/num_views deg clockwise. Views render in parallel.
  Panorama renderPanorama(const Vec3& agent_position, double agent_yaw,
                          const core::CameraRigConfig& rig, bool with_rgb = true,
                          bool with_depth = true) const;

  /// Casts the primary rays of `frames` 256 x 256 views around `pose` (view k turned k * 360 /
  /// frames deg clockwise), the packets a panorama's depth views cast, and returns how many hit:
  /// the bare ray caster's throughput (no shading, no output images), bench_sim's ceiling.
  size_t castRays(const CameraPose& pose, int frames) const;

  const Scene& scene() const { return scene_; }
  int threads() const;

 private:
  void rgbInto(const CameraPose& pose, const core::CameraSpec& camera, core::ImageU8& out,
               bool serial) const;
  void depthInto(const CameraPose& pose, const core::DepthSpec& camera, core::ImageF32& out,
                 bool serial) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  const Scene& scene_;
};

/// Applies a depth spec's normalisation in place (metres -> [0, 1] when spec.normalize).
void encodeDepth(core::ImageF32& depth_m, const core::DepthSpec& spec);

}  // namespace smartway::sim
