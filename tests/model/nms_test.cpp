#include "model/nms.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

namespace smartway::model {
namespace {

// Logits that are low everywhere except the given cells.
torch::Tensor peaks(const std::vector<std::tuple<int, int, float>>& cells) {
  auto l = torch::full({120, 12}, -20.f);
  for (const auto& [r, c, v] : cells) l[r][c] = v;
  return l;
}

TEST(Nms, FirstPickIsTheGlobalMaximumWithItsSoftmaxValue) {
  const auto w = extractWaypoints(peaks({{30, 4, 5.f}, {80, 9, 4.f}}));
  ASSERT_GE(w.size(), 2u);
  EXPECT_EQ(w[0].row, 30);
  EXPECT_EQ(w[0].column, 4);
  const double expected = std::exp(5.0) / (std::exp(5.0) + std::exp(4.0) + 1438 * std::exp(-20.0));
  EXPECT_NEAR(w[0].score, expected, 1e-5);
  EXPECT_NEAR(w[0].distance_m, 1.25, 1e-9);
  EXPECT_NEAR(w[0].bearing_rad, 3.14159265358979 / 2, 1e-9);
  EXPECT_EQ(w[1].row, 80);
}

TEST(Nms, SuppressesInsideTheWindowOnly) {
  // Second peak 5 rows away: suppressed. 6 rows away: kept.
  auto w = extractWaypoints(peaks({{40, 3, 5.f}, {45, 3, 4.f}}), {2});
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[1].row, 45);
  w = extractWaypoints(peaks({{40, 3, 5.f}, {46, 3, 4.f}}), {2});
  EXPECT_EQ(w[1].row, 46);
  EXPECT_EQ(w[1].column, 3);
}

TEST(Nms, WrapsAtTheSeam) {
  // Rows 118 and 2 are 4 rows apart across the seam: the second is suppressed.
  auto w = extractWaypoints(peaks({{118, 5, 5.f}, {2, 5, 4.f}}), {2});
  ASSERT_EQ(w.size(), 2u);
  EXPECT_FALSE(w[1].row == 2 && w[1].column == 5);
  // Upstream pads one row only, so it keeps the second peak across the seam.
  NmsOptions compat;
  compat.max_waypoints = 2;
  compat.cwp_compat = true;
  w = extractWaypoints(peaks({{118, 5, 5.f}, {2, 5, 4.f}}), compat);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[1].row, 2);
}

TEST(Nms, KLimitAndScoreThreshold) {
  std::vector<std::tuple<int, int, float>> many;
  for (int r = 0; r < 120; r += 12) many.push_back({r, 0, 3.f});
  EXPECT_EQ(extractWaypoints(peaks(many)).size(), 5u);
  NmsOptions eight;
  eight.max_waypoints = 8;
  EXPECT_EQ(extractWaypoints(peaks(many), eight).size(), 8u);
  NmsOptions strict;
  strict.min_score = 0.5;  // each of the ten peaks has ~0.1
  EXPECT_TRUE(extractWaypoints(peaks(many), strict).empty());
}

TEST(Nms, ColumnsDoNotWrapByDefault) {
  // Columns 0 and 11 are 11 apart: outside the 7-column window, both kept, same row.
  auto w = extractWaypoints(peaks({{50, 0, 5.f}, {50, 11, 4.f}}), {2});
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[1].column, 11);
  // Upstream's one-sided wrap: |11 - 0 + 12| ... min(11, 23) = 11 for (0 -> 11); from 11 to 0:
  // min(|0 - 11|, |0 - 11 + 12|) = 1, inside the window.
  NmsOptions compat;
  compat.max_waypoints = 2;
  compat.cwp_compat = true;
  w = extractWaypoints(peaks({{50, 11, 5.f}, {50, 0, 4.f}}), compat);
  ASSERT_FALSE(w.empty());
  EXPECT_FALSE(w.size() == 2 && w[1].column == 0 && w[1].row == 50);
}

TEST(Nms, CompatTrueDivisionShiftsTheRowWindow) {
  // Pick at (row 40, col 11): upstream's row is 41 + 11/12 in padded rows, i.e. 40.92 real:
  // a peak 6 rows below (46) falls inside |46 - 40.92| <= 5... no: 5.08 > 5. Row 45 at col 11
  // is within in both; row 35 (5.92 above) is outside for upstream, inside for the fixed code.
  NmsOptions fixed, compat;
  fixed.max_waypoints = compat.max_waypoints = 2;
  compat.cwp_compat = true;
  const auto l = peaks({{40, 11, 5.f}, {35, 11, 4.f}});
  auto w = extractWaypoints(l, fixed);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[1].row, 35);  // suppressed: 5 rows away
  w = extractWaypoints(l, compat);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[1].row, 35);  // survives upstream's shifted window
}

TEST(Nms, MapHoldsSoftmaxAtKeptCells) {
  const auto m = nmsMap(peaks({{10, 2, 6.f}}));
  EXPECT_GT(m[10][2].item<float>(), 0.9f);
  EXPECT_EQ((m > 0).sum().item<int64_t>(), 5);
  EXPECT_THROW(extractWaypoints(torch::zeros({12, 120})), c10::Error);
}

}  // namespace
}  // namespace smartway::model
