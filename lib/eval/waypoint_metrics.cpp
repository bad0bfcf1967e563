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
      const float v = nms[a * PolarGrid::kColumns + d];
      if (v > best_v) best_v = v, best = d;
    }
    if (best >= 0) out.push_back({a, best});
  }
  return out;
}

Vec3 candidatePosition(const Vec3& source, double yaw, int row, int column, bool cwp_compat) {
  double bearing = PolarGrid::bearingRadOfRow(row);
  if (cwp_compat) bearing = -bearing;  // WZ rebuilds predictions with +sin where GT has -sin
  return source + core::directionOfBearing(yaw, bearing) * static_cast<float>(PolarGrid::distanceOfColumn(column));
}

namespace {
// Nearest horizontal distance from p to any of `set`.
double nearest(const Vec3& p, const std::vector<Vec3>& set) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& q : set) best = std::min(best, static_cast<double>((q - p).horizontalNorm()));
  return best;
}
}  // namespace

void WaypointMetricsAccumulator::add(const WaypointEvalSample& s) {
  ++samples_;
  const auto cand = candidates(s.nms);
  std::vector<Vec3> pred;
  for (const auto& [a, d] : cand) {
    const int cell = a * PolarGrid::kColumns + d;
    ++candidates_;
    open_ += s.obstacle[cell] == 0;
    open_occ_ += s.occupancy[cell] == 1;
    target_sum_ += s.target[cell];
    pred.push_back(candidatePosition(s.source, s.yaw, a, d, compat_));
  }
  const double delta = static_cast<double>(cand.size()) - static_cast<double>(s.neighbours.size());
  delta_ += delta;
  delta_abs_ += std::abs(delta);
  if (pred.empty() || s.neighbours.empty()) return;  // distances need both sides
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
  chamfer_ += 0.5 * (pred_to_gt + gt_to_pred);
  hausdorff_ += std::max(max_pred, max_gt);
  pred_distance_ += gt_to_pred;
  ++distance_samples_;
}

WaypointMetrics WaypointMetricsAccumulator::result() const {
  WaypointMetrics m;
  m.num_samples = samples_;
  if (samples_ > 0) m.num_delta = delta_ / samples_, m.num_delta_abs = delta_abs_ / samples_;
  if (candidates_ > 0) {
    m.open_pct = 100.0 * open_ / candidates_;
    m.open_occ_pct = 100.0 * open_occ_ / candidates_;
    m.wayscore = target_sum_ / candidates_;
  }
  if (distance_samples_ > 0) {
    m.chamfer = chamfer_ / distance_samples_;
    m.hausdorff = hausdorff_ / distance_samples_;
    m.pred_distance = pred_distance_ / distance_samples_;
  }
  return m;
}

}  // namespace smartway::eval
