#pragma once
// Layer eval: metrics as pure functions of arrays and paths. Never reads files, renders or runs
// networks.
//
// Waypoint metrics of CWP's eval.py (docs/reference.md section 6), as pure functions.
//
// Per sample the candidates are, for every heatmap row the NMS map keeps, that row's best
// column. Then:
//   open_pct       candidates on cells the obstacle map leaves open, pooled, percent
//   open_occ_pct   the same against the occupancy mask (1 = free), percent
//   wayscore       S_way, per sample then averaged over samples:
//                    default  the mean target value at the sample's candidates (one per row);
//                    compat   WZ: the target summed under every cell the NMS kept (a row can
//                             keep two) / the number of candidate rows.
//                  A sample without candidates scores 0.
//   num_delta      mean of (#candidates - #ground-truth positions); num_delta_abs its |.|
//   chamfer        d_C = (mean over predictions of the nearest GT + mean over GT of the
//                  nearest prediction) / 2, metres, x-z plane, mean over samples
//   hausdorff      d_H = max of both directed maxima; pred_distance = mean over GT of the
//                  nearest prediction
// Candidate (row a, column d) sits at source + (d + 1) 0.25 m along bearing a of the sample's
// yaw. `cwp_compat` mirrors the predictions left-right as WZ's code does. The ground-truth list
// is the sample's `neighbours`: every neighbour by default, WZ's narrower list in compat mode
// (data::cwpGroundTruthNeighbours); the caller chooses (train::evalSampleOf).
#include <array>
#include <cstdint>
#include <vector>

#include "core/geometry.h"
#include "core/polar_grid.h"

namespace smartway::eval {

using core::CellMask;
using core::Heatmap;
using core::kCells;
using core::Vec3;

struct WaypointEvalSample {
  Heatmap nms{};         ///< NMS map: > 0 at kept cells
  Heatmap target{};      ///< ground-truth heatmap
  CellMask obstacle{};   ///< 1 = blocked
  CellMask occupancy{};  ///< 1 = free
  Vec3 source;
  double yaw = 0.0;
  std::vector<Vec3> neighbours;  ///< the ground-truth positions (see above)
};

/// One sample's share of the metrics.
struct WaypointSampleMetrics {
  int candidates = 0, open = 0, open_occ = 0;
  double wayscore = 0;         ///< this sample's S_way (see above)
  double delta = 0;            ///< #candidates - #ground truth
  bool has_distances = false;  ///< both sides non-empty
  double chamfer = 0, hausdorff = 0, pred_distance = 0;
};

/// The metrics of one sample.
WaypointSampleMetrics evaluateSample(const WaypointEvalSample& sample, bool cwp_compat = false);

struct WaypointMetrics {
  double num_delta_abs = 0, num_delta = 0, open_pct = 0, open_occ_pct = 0, wayscore = 0;
  double pred_distance = 0, chamfer = 0, hausdorff = 0;
  int64_t num_samples = 0;
};

/// Candidate cells (row, column) of one NMS map.
std::vector<std::pair<int, int>> candidates(const Heatmap& nms);
/// World position of a candidate cell.
Vec3 candidatePosition(const Vec3& source, double yaw, int row, int column,
                       bool cwp_compat = false);

/// Accumulates samples; result() gives the metrics.
class WaypointMetricsAccumulator {
 public:
  explicit WaypointMetricsAccumulator(bool cwp_compat = false) : compat_(cwp_compat) {}
  void add(const WaypointEvalSample& sample);
  void add(const WaypointSampleMetrics& sample);
  WaypointMetrics result() const;

 private:
  bool compat_;
  int64_t samples_ = 0, candidates_ = 0, open_ = 0, open_occ_ = 0, distance_samples_ = 0;
  double wayscore_ = 0, delta_ = 0, delta_abs_ = 0, chamfer_ = 0, hausdorff_ = 0,
         pred_distance_ = 0;
};

}  // namespace smartway::eval
