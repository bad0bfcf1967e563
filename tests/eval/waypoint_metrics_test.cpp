#include "eval/waypoint_metrics.h"

#include <gtest/gtest.h>

namespace smartway::eval {
namespace {

int cell(int row, int col) { return row * 12 + col; }

// An agent at the origin facing -Z with one ground-truth neighbour 1.5 m ahead and one 2 m right.
WaypointEvalSample sample() {
  WaypointEvalSample s;
  s.neighbours = {{0.f, 0.f, -1.5f}, {2.f, 0.f, 0.f}};
  s.target[cell(0, 5)] = 10.f;
  s.target[cell(30, 7)] = 10.f;
  return s;
}

TEST(WaypointMetrics, PerfectPredictionsScoreZeroDistance) {
  auto s = sample();
  s.nms[cell(0, 5)] = 0.3f;   // 1.5 m ahead
  s.nms[cell(30, 7)] = 0.2f;  // 2.0 m right
  for (auto& o : s.occupancy) o = 1;
  WaypointMetricsAccumulator acc;
  acc.add(s);
  const auto m = acc.result();
  EXPECT_NEAR(m.chamfer, 0.0, 1e-5);
  EXPECT_NEAR(m.hausdorff, 0.0, 1e-5);
  EXPECT_DOUBLE_EQ(m.open_pct, 100.0);
  EXPECT_DOUBLE_EQ(m.open_occ_pct, 100.0);
  EXPECT_DOUBLE_EQ(m.wayscore, 10.0);
  EXPECT_DOUBLE_EQ(m.num_delta, 0.0);
  EXPECT_EQ(m.num_samples, 1);
}

TEST(WaypointMetrics, DistancesDeltaAndOpenness) {
  auto s = sample();
  s.nms[cell(0, 7)] = 0.5f;  // 2.0 m ahead: 0.5 m past the first neighbour
  s.obstacle[cell(0, 7)] = 1;
  WaypointMetricsAccumulator acc;
  acc.add(s);
  const auto m = acc.result();
  // pred->gt: 0.5; gt->pred: (0.5 + hypot(2, 2)) / 2.
  const double gt_to_pred = (0.5 + std::hypot(2.0, 2.0)) / 2;
  EXPECT_NEAR(m.pred_distance, gt_to_pred, 1e-5);
  EXPECT_NEAR(m.chamfer, 0.5 * (0.5 + gt_to_pred), 1e-5);
  EXPECT_NEAR(m.hausdorff, std::hypot(2.0, 2.0), 1e-5);
  EXPECT_DOUBLE_EQ(m.num_delta, -1.0);
  EXPECT_DOUBLE_EQ(m.num_delta_abs, 1.0);
  EXPECT_DOUBLE_EQ(m.open_pct, 0.0);
  EXPECT_DOUBLE_EQ(m.wayscore, 0.0);
}

TEST(WaypointMetrics, OneCandidatePerRow) {
  WaypointEvalSample s;
  s.nms[cell(10, 2)] = 0.1f;
  s.nms[cell(10, 6)] = 0.4f;
  const auto c = candidates(s.nms);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0], std::make_pair(10, 6));
}

TEST(WaypointMetrics, CompatMirrorsPredictions) {
  auto s = sample();
  s.nms[cell(30, 7)] = 0.5f;  // exactly the neighbour 2 m to the right
  WaypointMetricsAccumulator right, wz(true);
  right.add(s);
  wz.add(s);
  const Vec3 mirrored = candidatePosition({0, 0, 0}, 0.0, 30, 7, true);
  EXPECT_NEAR(mirrored.x, -2.f, 1e-5);  // WZ puts it on the left
  EXPECT_LT(right.result().pred_distance, wz.result().pred_distance);
}

TEST(WaypointMetrics, YawRotatesCandidates) {
  const Vec3 p = candidatePosition({1.f, 0.f, 1.f}, core::kPi / 2, 0, 3);  // facing -X, 1 m
  EXPECT_NEAR(p.x, 0.f, 1e-5);
  EXPECT_NEAR(p.z, 1.f, 1e-5);
}

}  // namespace
}  // namespace smartway::eval
