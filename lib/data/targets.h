#pragma once
// Layer data: navigation graphs, waypoint targets, the HDF5 dataset schema, its reader and
// builder. Never runs a network, trains or evaluates.
//
// Per-viewpoint training targets of the waypoint predictor (docs/reference.md sections 3 and 4),
// as pure functions on the PolarGrid (core/polar_grid.h: row = clockwise bearing, column =
// distance). Maps are row-major [120][12].
//
//   heatmap    CWP ground truth: per row the farther neighbour, Gaussian blur (sigma 1 row,
//              2 columns; rows wrap, columns zero-padded), scaled to a peak of 10.
//   obstacle   CWP navigability: 1 = blocked. Per row, walk 0.25 m steps without sliding; the
//              distance reached before the first collision opens columns [0, floor(d / 0.25)).
//   occupancy  SmartWay mask M: 1 = free. From depth views, D = the nearest obstacle point per
//              row (only points in a height band the agent can hit); M[row][j] = (0.25 (j+1) <= D).
//
// `cwp_compat` reproduces WZ's target quirks: neighbours nearer than 0.25 m or 3.25 m and
// farther land in column 10 (Python's index -2) instead of being skipped, and a nearer
// neighbour seen before a farther one in the same row keeps its cell.
#include <array>
#include <cstdint>
#include <vector>

#include "core/camera_rig.h"
#include "core/geometry.h"
#include "core/image.h"
#include "core/polar_grid.h"

namespace smartway::core {
class ConfigSection;
}
namespace smartway::sim {
class NavMesh;
}

namespace smartway::data {

using core::Vec3;
// The cell layout is core's (core/polar_grid.h); these names refer to it.
using core::cellIndex;
using core::CellMask;
using core::Heatmap;
using core::kCells;

struct TargetConfig {
  double peak = 10.0;            ///< heatmap maximum after scaling
  double sigma_rows = 1.0;       ///< Gaussian sigma along the angle axis, rows (3 deg each)
  double sigma_columns = 2.0;    ///< Gaussian sigma along the distance axis, columns (0.25 m each)
  double min_masked_peak = 7.5;  ///< drop a viewpoint whose obstacle-masked maximum is lower
  bool cwp_compat = false;       ///< reproduce WZ's column quirks (see above)
  double occupancy_min_height_m = 0.1;  ///< obstacle band above the agent's base, metres
  double occupancy_max_height_m = 1.5;  ///< up to the agent height, metres
  /// Depth views the occupancy mask reads; empty (the default): coveringViews of the rig.
  std::vector<int> occupancy_views;

  static TargetConfig fromConfig(const core::ConfigSection& section);
};

/// Ground-truth heatmap of `neighbours` seen from `source` with `yaw`. All zero when no
/// neighbour falls in the grid.
Heatmap groundTruthHeatmap(const Vec3& source, double yaw, const std::vector<Vec3>& neighbours,
                           const TargetConfig& config);

/// WZ's ground-truth position list (docs/reference.md section 6): the neighbours, in stored order,
/// that survive its order-dependent "keep the farther" step of the target loop (out-of-range
/// ones included, as its column -2 quirk lets them through); a neighbour nearer than one kept
/// before it in the same row is not in the list. The positions CWP-compat evaluation compares
/// with; the default evaluates against every neighbour.
std::vector<Vec3> cwpGroundTruthNeighbours(const Vec3& source, double yaw,
                                           const std::vector<Vec3>& neighbours);

/// The Gaussian step alone: blurs a 0/1 map and scales it to `config.peak`.
Heatmap blurTargets(const Heatmap& ones, const TargetConfig& config);

/// Obstacle map from the distance reached per row (infinity: no collision within 12 steps).
CellMask obstacleMapFromReach(const std::array<double, core::PolarGrid::kRows>& reach_m);
/// The reach per row, probing the navmesh from `source` with 0.25 m steps without sliding.
std::array<double, core::PolarGrid::kRows> probeReach(const sim::NavMesh& navmesh,
                                                      const Vec3& source, double yaw);

/// The depth views that cover all 360 deg: SmartWay's 0/90/180/270 deg four when they do (a
/// depth field of view of at least 90 deg over 12 views: the habitat rig, as upstream), else
/// every view (the OAK-D's 80 deg leaves gaps between four views; twelve at 30 deg cover all).
std::vector<int> coveringViews(const core::CameraRigConfig& rig);

/// Nearest obstacle distance per row (metres, horizontal) from metric depth views of `rig`
/// (index = view number); rows without obstacle points read the rig's max depth.
std::array<double, core::PolarGrid::kRows> obstacleDistances(
    const std::vector<core::ImageF32>& depth_m, const core::CameraRigConfig& rig,
    const TargetConfig& config);
/// The occupancy mask M from those distances.
CellMask occupancyFromDistances(const std::array<double, core::PolarGrid::kRows>& distances_m);

/// "Obstacle first": zeroes target cells the obstacle map blocks. Returns whether the masked
/// maximum reaches config.min_masked_peak (the viewpoint is kept).
bool applyObstacleFirst(Heatmap& target, const CellMask& obstacle, const TargetConfig& config);

}  // namespace smartway::data
