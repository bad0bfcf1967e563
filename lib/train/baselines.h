#pragma once
// Layer train: feature cache, losses, the training loop, validation, baselines, data parallel.
// Never renders a scene or navigates.
//
// Checkpoint-free waypoint baselines, so the metrics table shows what training buys:
//   uniform     K waypoints at evenly spaced bearings (every 360/K deg), all at 2.0 m
//   free_space  from the depth views alone: per bearing the free distance D (the occupancy
//               pass), K greedy picks of the largest D (+-5 rows suppressed), each placed
//               0.5 m short of the obstacle (at most 3.0 m)
// Both return an NMS-style map: 1 at the chosen cells, 0 elsewhere.
#include <array>

#include "core/polar_grid.h"
#include "data/waypoint_store.h"

namespace smartway::train {

core::Heatmap uniformPriorMap(int k = 5);
core::Heatmap freeSpaceMap(const data::WaypointSample& sample, const core::CameraRigConfig& rig,
                                             int k = 5);

}  // namespace smartway::train
