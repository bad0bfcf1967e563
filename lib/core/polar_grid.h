#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// PolarGrid: geometry of the 120 x 12 waypoint heatmap P[row][column] (docs/reference.md section 1).
//
//   row a     bearing a * 3 deg CLOCKWISE from the agent's forward direction (0 = forward,
//             30 = 90 deg right, 60 = behind, 90 = 90 deg left). A bearing belongs to row
//             round(bearing / 3) mod 120, i.e. row a spans [3a - 1.5, 3a + 1.5) deg; rows wrap.
//   column d  distance: x in [0.25 (d + 1), 0.25 (d + 2)) m falls in column d, so the grid covers
//             [0.25, 3.25) m; nearer or farther points have no column. Column d decodes to
//             (d + 1) * 0.25 m, the near edge of its bin (as CWP decodes it).
//   view k    of a 12-view panorama (view k faces k * 30 deg clockwise) covers rows
//             10k - 5 ... 10k + 4 (mod 120): view 0 owns rows 115..119 and 0..4.
//   navigation angle  counter-clockwise radians as DC / Open-Nav use: 2 pi - a * 2 pi / 120
//             (row 0 gives 2 pi, the same direction as 0).
#include <array>
#include <cstdint>
#include <optional>

namespace smartway::core {

struct PolarGrid {
  static constexpr int kRows = 120;
  static constexpr int kColumns = 12;
  static constexpr int kViews = 12;
  static constexpr int kRowsPerView = kRows / kViews;
  static constexpr double kRowStepDeg = 360.0 / kRows;  // 3 deg
  static constexpr double kColumnStepM = 0.25;
  static constexpr double kMinDistanceM = kColumnStepM;                   // 0.25 m, inclusive
  static constexpr double kMaxDistanceM = kColumnStepM * (kColumns + 1);  // 3.25 m, exclusive

  /// Row index wrapped into [0, 120).
  static int wrapRow(int row) { return ((row % kRows) + kRows) % kRows; }
  /// Row of a clockwise bearing in degrees (any real value; wraps).
  static int rowOfBearingDeg(double bearing_deg);
  /// Row of a clockwise bearing in radians.
  static int rowOfBearingRad(double bearing_rad);
  /// Column of a horizontal distance in metres, or nullopt outside [0.25, 3.25).
  static std::optional<int> columnOfDistance(double distance_m);
  /// Clockwise bearing of a row's centre, degrees in [0, 360).
  static double bearingDegOfRow(int row) { return wrapRow(row) * kRowStepDeg; }
  static double bearingRadOfRow(int row);
  /// Distance a column decodes to, metres: (d + 1) * 0.25.
  static double distanceOfColumn(int column) { return (column + 1) * kColumnStepM; }
  /// Counter-clockwise navigation angle of a row (DC / Open-Nav convention), radians.
  static double navigationAngleOfRow(int row);
  /// The view (0..11) whose 30 deg sector holds a row.
  static int viewOfRow(int row) { return wrapRow(row + kRowsPerView / 2) / kRowsPerView; }
  /// First row of view k's sector (10k - 5, wrapped); the sector is 10 consecutive rows.
  static int firstRowOfView(int view) { return wrapRow(view * kRowsPerView - kRowsPerView / 2); }
};

/// Cells of the grid; maps are stored row-major [120][12], cell (row, column) at cellIndex.
inline constexpr int kCells = PolarGrid::kRows * PolarGrid::kColumns;
inline constexpr int cellIndex(int row, int column) { return row * PolarGrid::kColumns + column; }
/// A real value per cell (heatmaps, logits, NMS maps).
using Heatmap = std::array<float, kCells>;
/// A 0/1 value per cell (obstacle map: 1 = blocked; occupancy mask: 1 = free).
using CellMask = std::array<uint8_t, kCells>;

}  // namespace smartway::core
