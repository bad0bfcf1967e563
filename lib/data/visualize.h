#pragma once
// Layer data: navigation graphs, waypoint targets, the HDF5 dataset schema, its reader and
// builder. Never runs a network, trains or evaluates.
//
// Pictures of waypoint samples for people: the 12 RGB views side by side, and under them the
// target heatmap, the obstacle map and the occupancy mask drawn on the same bearing axis
// (view k's centre column is bearing k * 30 deg, 10 heatmap rows per view; distance grows
// downwards, 0.25 m per band row), each band under a caption line that says what it shows.
#include "core/camera_rig.h"
#include "core/image.h"
#include "data/waypoint_store.h"

namespace smartway::data {

/// Height of the caption line above each band, pixels.
inline constexpr int kCaptionPx = 16;
inline constexpr const char* kHeatmapCaption =
    "target heatmap: bearing across (view k at k x 30 deg), distance down (0.25 m a row, 12 rows)";
inline constexpr const char* kMarksCaption = "; cyan: predicted waypoints";
inline constexpr const char* kObstacleCaption = "obstacle map: dark = blocked";
inline constexpr const char* kOccupancyCaption = "occupancy mask M from depth: light = free";

/// `cell_px`: height of one distance column in the bands. `marks` (row, column) cells, e.g. the
/// predicted waypoints, are drawn as cyan boxes in the heatmap band and cyan ticks on the views.
core::ImageU8 sampleOverview(const WaypointSample& sample, int cell_px = 6,
                             const std::vector<std::pair<int, int>>& marks = {});

/// Colours a value in [0, 1] (black - red - yellow - white).
std::array<uint8_t, 3> heatColour(float v);

}  // namespace smartway::data
