#include "eval/waypoint_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace smartway::eval {
using core::PolarGrid;

std::vector<std::pair<int, int>> candidates(const Heatmap& nms) {
  std::vector<std::pair<int, int>> out;
  for (int a = 0; a < PolarGrid::kRows; ++a) {
    int best = -1;
    float best_v = 0.f;
    for (int d = 0; d < PolarGrid::kColumns; ++d) {
      const float v = nms[core::cellIndex(a, d)];
      if (v > best_v) {
        best_v = v;
        best = d;
      }
    }
    if (best >= 0) out.push_back({a, best});
  }
  return out;
}

Vec3 candidatePosition(const Vec3& source, double yaw, int row, int column, bool cwp_compat) {
  double bearing = PolarGrid::bearingRadOfRow(row);
  if (cwp_compat) bearing = -bearing;  // WZ rebuilds predictions with +sin where GT has -sin
  return source + core::directionOfBearing(yaw, bearing) *
                      static_cast<float>(PolarGrid::distanceOfColumn(column));
}

namespace {
// Nearest horizontal distance from p to any of `set`.
double nearest(const Vec3& p, const std::vector<Vec3>& set) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& q : set) best = std::min(best, static_cast<double>((q - p).horizontalNorm()));
  return best;
}
}  // namespace

WaypointSampleMetrics evaluateSample(const WaypointEvalSample& s, bool compat) {
  WaypointSampleMetrics m;
  const auto cand = candidates(s.nms);
  std::vector<Vec3> pred;
  double target_at_candidates = 0;
  for (const auto& [a, d] : cand) {
    const int cell = core::cellIndex(a, d);
    ++m.candidates;
    m.open += s.obstacle[cell] == 0;
    m.open_occ += s.occupancy[cell] == 1;
    target_at_candidates += s.target[cell];
    pred.push_back(candidatePosition(s.source, s.yaw, a, d, compat));
  }
  if (!cand.empty()) {
    if (compat) {  // WZ: every kept cell counts, divided by the candidate rows
      double kept = 0;
      for (int c = 0; c < core::kCells; ++c)
        if (s.nms[c] > 0) kept += s.target[c];
      m.wayscore = kept / cand.size();
    } else {
      m.wayscore = target_at_candidates / cand.size();
    }
  }
  m.delta = static_cast<double>(cand.size()) - static_cast<double>(s.neighbours.size());
  if (pred.empty() || s.neighbours.empty()) return m;  // distances need both sides
  double pred_to_gt = 0, gt_to_pred = 0, max_pred = 0, max_gt = 0;
  for (const auto& p : pred) {
    const double d = nearest(p, s.neighbours);
    pred_to_gt += d;
    max_pred = std::max(max_pred, d);
  }
  for (const auto& g : s.neighbours) {
    const double d = nearest(g, pred);
    gt_to_pred += d;
    max_gt = std::max(max_gt, d);
  }
  pred_to_gt /= pred.size();
  gt_to_pred /= s.neighbours.size();
  m.has_distances = true;
  m.chamfer = 0.5 * (pred_to_gt + gt_to_pred);
  m.hausdorff = std::max(max_pred, max_gt);
  m.pred_distance = gt_to_pred;
  return m;
}

void WaypointMetricsAccumulator::add(const WaypointEvalSample& s) {
  add(evaluateSample(s, compat_));
}

void WaypointMetricsAccumulator::add(const WaypointSampleMetrics& m) {
  ++samples_;
  candidates_ += m.candidates;
  open_ += m.open;
  open_occ_ += m.open_occ;
  wayscore_ += m.wayscore;
  delta_ += m.delta;
  delta_abs_ += std::abs(m.delta);
  if (!m.has_distances) return;
  chamfer_ += m.chamfer;
  hausdorff_ += m.hausdorff;
  pred_distance_ += m.pred_distance;
  ++distance_samples_;
}

WaypointMetrics WaypointMetricsAccumulator::result() const {
  WaypointMetrics m;
  m.num_samples = samples_;
  if (samples_ > 0) {
    m.num_delta = delta_ / samples_;
    m.num_delta_abs = delta_abs_ / samples_;
    m.wayscore = wayscore_ / samples_;
  }
  if (candidates_ > 0) {
    m.open_pct = 100.0 * open_ / candidates_;
    m.open_occ_pct = 100.0 * open_occ_ / candidates_;
  }
  if (distance_samples_ > 0) {
    m.chamfer = chamfer_ / distance_samples_;
    m.hausdorff = hausdorff_ / distance_samples_;
    m.pred_distance = pred_distance_ / distance_samples_;
  }
  return m;
}

}  // namespace smartway::eval
