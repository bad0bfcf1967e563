#pragma once
// Layer data: navigation graphs, waypoint targets, the HDF5 dataset schema, its reader and
// builder. Never runs a network, trains or evaluates.
//
// Checkpoint-free waypoint baselines, so the metrics table shows what training buys:
//   uniform     K waypoints at evenly spaced bearings (every 360/K deg), all at 2.0 m
//   free_space  from the depth views alone: per bearing the free distance D (the occupancy
//               pass), K greedy picks of the largest D (+-5 rows suppressed), each placed
//               0.5 m short of the obstacle (at most 3.0 m)
// Both return an NMS-style map: 1 at the chosen cells, 0 elsewhere. eval_waypoint scores them
// next to a trained predictor; eval_vln uses them as untrained candidate sources.
#include <vector>

#include "core/camera_rig.h"
#include "core/image.h"
#include "core/polar_grid.h"

namespace smartway::data {

core::Heatmap uniformPriorMap(int k = 5);
/// `metric_depth`: the rig's depth views in metres (sim::Renderer's panorama; decode stored
/// views with decodeDepthViews).
core::Heatmap freeSpaceMap(const std::vector<core::ImageF32>& metric_depth,
                           const core::CameraRigConfig& rig, int k = 5);
/// Stored (possibly normalised) depth views back to metres.
std::vector<core::ImageF32> decodeDepthViews(std::vector<core::ImageF32> views,
                                             const core::DepthSpec& spec);

}  // namespace smartway::data
