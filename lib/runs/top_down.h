#pragma once
// Layer runs: run orchestration: eval_vln, the robot step, the run's navigators. Never trains
// a network or writes datasets.
//
// Top-down pictures of an episode for people: the navmesh (light: walkable), the house's
// furniture boxes when a sidecar is known, the reference path (green), the agent's path (blue)
// with its collisions (red), the candidates offered at each step (orange), the start (green
// dot) and the goal with its success radius (red), a key to those colours on the last line.
// North (-Z) is up, +X right.
#include "core/image.h"
#include "nav/episode.h"
#include "nav/runner.h"
#include "nav/scene_assets.h"

namespace smartway::runs {

/// `metres_per_px`: the map scale, (0, 1].
core::ImageU8 topDownMap(const nav::SceneAssets& scene, const nav::Episode& episode,
                         const nav::EpisodeResult& result, double success_radius,
                         double metres_per_px = 0.05);

}  // namespace smartway::runs
