#pragma once
// Layer eval: metrics as pure functions of arrays and paths. Never reads files, renders or runs
// networks.
//
// Waypoint metrics of CWP's eval.py (reference.md section 6), as pure functions.
//
// Per sample the candidates are, for every heatmap row the NMS map keeps, that row's best
// column. Then:
//   open_pct       candidates on cells the obstacle map leaves open, pooled, percent
//   open_occ_pct   the same against the occupancy mask (1 = free), percent
//   wayscore       S_way: target value at the candidates / number of candidates, pooled
//   num_delta      mean of (#candidates - #ground-truth neighbours); num_delta_abs its |.|
//   chamfer        d_C = (mean over predictions of the nearest GT + mean over GT of the
//                  nearest prediction) / 2, metres, x-z plane, mean over samples
//   hausdorff      d_H = max of both directed maxima; pred_distance = mean over GT of the
//                  nearest prediction
// Candidate (row a, column d) sits at source + (d + 1) 0.25 m along bearing a of the sample's
// yaw. `cwp_compat` mirrors the predictions left-right as WZ's code does.
#include <array>
#include <cstdint>
#include <vector>

#include "core/geometry.h"
#include "core/polar_grid.h"

namespace smartway::eval {

using core::Vec3;
using core::CellMask;
using core::Heatmap;
using core::kCells;

struct WaypointEvalSample {
  Heatmap nms{};        ///< NMS map: > 0 at kept cells
  Heatmap target{};     ///< ground-truth heatmap
  CellMask obstacle{};  ///< 1 = blocked
  CellMask occupancy{}; ///< 1 = free
  Vec3 source;
  double yaw = 0.0;
  std::vector<Vec3> neighbours;          ///< all ground-truth positions
};

struct WaypointMetrics {
  double num_delta_abs = 0, num_delta = 0, open_pct = 0, open_occ_pct = 0, wayscore = 0;
  double pred_distance = 0, chamfer = 0, hausdorff = 0;
  int64_t num_samples = 0;
};

/// Candidate cells (row, column) of one NMS map.
std::vector<std::pair<int, int>> candidates(const Heatmap& nms);
/// World position of a candidate cell.
Vec3 candidatePosition(const Vec3& source, double yaw, int row, int column, bool cwp_compat = false);

/// Accumulates samples; result() gives the metrics.
class WaypointMetricsAccumulator {
 public:
  explicit WaypointMetricsAccumulator(bool cwp_compat = false) : compat_(cwp_compat) {}
  void add(const WaypointEvalSample& sample);
  WaypointMetrics result() const;

 private:
  bool compat_;
  int64_t samples_ = 0, candidates_ = 0, open_ = 0, open_occ_ = 0, distance_samples_ = 0;
  double target_sum_ = 0, delta_ = 0, delta_abs_ = 0, chamfer_ = 0, hausdorff_ = 0, pred_distance_ = 0;
};

}  // namespace smartway::eval
