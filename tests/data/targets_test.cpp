#include "data/targets.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/config.h"
#include "core/json_io.h"
#include "sim/fixtures.h"
#include "sim/navmesh.h"
#include "sim/renderer.h"
#include "testing/support.h"

namespace smartway::data {
namespace {
using core::PolarGrid;

int argmaxCell(const Heatmap& h) {
  return static_cast<int>(std::max_element(h.begin(), h.end()) - h.begin());
}

// A neighbour at `bearing_deg` clockwise and `dist` metres from an agent at the origin with yaw 0.
Vec3 at(double bearing_deg, double dist) {
  return core::directionOfBearing(0.0, core::degToRad(bearing_deg)) * static_cast<float>(dist);
}

TEST(Targets, NeighbourAheadPeaksAtRowZeroColumnFive) {
  const Heatmap h = groundTruthHeatmap({0, 0, 0}, 0.0, {at(0, 1.5)}, {});
  EXPECT_EQ(argmaxCell(h), cellIndex(0, 5));
  EXPECT_FLOAT_EQ(h[cellIndex(0, 5)], 10.f);
  // sigma 2 columns: one column away exp(-1/8) of the peak; one row away exp(-1/2).
  EXPECT_NEAR(h[cellIndex(0, 6)], 10 * std::exp(-1.0 / 8), 1e-4);
  EXPECT_NEAR(h[cellIndex(1, 5)], 10 * std::exp(-0.5), 1e-4);
}

TEST(Targets, NeighbourNinetyRightPeaksAtRowThirty) {
  const Heatmap h = groundTruthHeatmap({0, 0, 0}, 0.0, {at(90, 2.0)}, {});
  EXPECT_EQ(argmaxCell(h), cellIndex(30, 7));
}

TEST(Targets, YawRotatesTheFrame) {
  // A point at world -X is straight ahead of an agent that turned left to face -X (yaw pi/2).
  const Heatmap h = groundTruthHeatmap({0, 0, 0}, core::kPi / 2, {{-2.f, 0.f, 0.f}}, {});
  EXPECT_EQ(argmaxCell(h), cellIndex(0, 7));
}

TEST(Targets, NeighbourAt359SpreadsAcrossTheSeam) {
  const Heatmap h = groundTruthHeatmap({0, 0, 0}, 0.0, {at(359, 1.0)}, {});
  EXPECT_EQ(argmaxCell(h), cellIndex(0, 3));  // 359 deg rounds to row 0
  const Heatmap g = groundTruthHeatmap({0, 0, 0}, 0.0, {at(357, 1.0)}, {});
  EXPECT_EQ(argmaxCell(g), cellIndex(119, 3));
  EXPECT_NEAR(g[cellIndex(0, 3)], g[cellIndex(118, 3)], 1e-5);  // symmetric across the seam
  EXPECT_GT(g[cellIndex(1, 3)], 0.5f);
  EXPECT_GT(g[cellIndex(116, 3)], 0.f);
}

TEST(Targets, FartherNeighbourOfARowWins) {
  const Heatmap h = groundTruthHeatmap({0, 0, 0}, 0.0, {at(1, 2.5), at(0, 1.0)}, {});
  EXPECT_EQ(argmaxCell(h), cellIndex(0, 9));
  EXPECT_LT(h[cellIndex(0, 3)], 1.f);
}

TEST(Targets, OutOfRangeNeighboursAreSkippedUnlessCompat) {
  const Heatmap none = groundTruthHeatmap({0, 0, 0}, 0.0, {at(0, 4.0), at(90, 0.1)}, {});
  EXPECT_EQ(*std::max_element(none.begin(), none.end()), 0.f);
  TargetConfig compat;
  compat.cwp_compat = true;
  const Heatmap wz = groundTruthHeatmap({0, 0, 0}, 0.0, {at(0, 4.0)}, compat);
  EXPECT_EQ(argmaxCell(wz), cellIndex(0, 10));  // WZ: column -2
}

TEST(Targets, MatchesScipyReferenceOnRandomNeighbourSets) {
  smartway::testing::TempDir dir;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> pos(-4.f, 4.f), yaw(0.f, 6.28f);
  nlohmann::json cases = nlohmann::json::array();
  std::vector<std::pair<Vec3, double>> sources;
  std::vector<std::vector<Vec3>> sets;
  for (int c = 0; c < 40; ++c) {
    const Vec3 s{pos(rng) * 0.2f, 0.f, pos(rng) * 0.2f};
    const double h = yaw(rng);
    std::vector<Vec3> n(1 + c % 7);
    for (auto& p : n) p = {pos(rng), 0.f, pos(rng)};
    nlohmann::json jn = nlohmann::json::array();
    for (const auto& p : n) jn.push_back({p.x, p.y, p.z});
    cases.push_back({{"source", {s.x, s.y, s.z}}, {"yaw", h}, {"neighbours", jn}});
    sources.push_back({s, h});
    sets.push_back(n);
  }
  for (bool compat : {false, true}) {
    core::writeJsonAtomic(dir / "in.json", {{"cases", cases}, {"compat", compat}});
    const auto r = smartway::testing::runCommand(
        smartway::testing::python() + " tests/data/heatmap_reference.py " +
        (dir / "in.json").string() + " " + (dir / "out.json").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto ref = core::readJson(dir / "out.json")["heatmaps"];
    TargetConfig cfg;
    cfg.cwp_compat = compat;
    double worst = 0;
    for (size_t c = 0; c < sets.size(); ++c) {
      const Heatmap h = groundTruthHeatmap(sources[c].first, sources[c].second, sets[c], cfg);
      for (int i = 0; i < kCells; ++i)
        worst = std::max(worst, std::abs(h[i] - ref[c][i].get<double>()));
    }
    EXPECT_LT(worst, 1e-4) << "compat " << compat;
  }
}

// A 20 x 20 m floor with a wall whose face is 2.0 m ahead of an agent at the origin (yaw 0).
sim::Scene wallAhead() {
  sim::Scene s = sim::fixtures::floorScene(20.f);
  sim::fixtures::addBoxObject(s, "wall_0", {-10.f, 0.f, -2.3f}, {10.f, 2.5f, -2.0f});
  return s;
}

TEST(Targets, WallTwoMetresAheadClosesTheObstacleMap) {
  const sim::NavMesh nav = sim::NavMesh::build(wallAhead());
  const Vec3 agent = *nav.snap({0.f, 0.f, 0.f});
  const auto reach = probeReach(nav, agent, 0.0);
  // The agent (radius 0.1 m, plus Recast's border voxel) stops 1.85-1.9 m ahead, so
  // floor(reach / 0.25) = 7: columns 0-6 (decoding to 0.25-1.75 m) open, 7-11 blocked.
  EXPECT_GT(reach[0], 1.75);
  EXPECT_LT(reach[0], 2.0);
  const CellMask o = obstacleMapFromReach(reach);
  for (int d = 0; d < 12; ++d) EXPECT_EQ(o[cellIndex(0, d)], d < 7 ? 0 : 1) << "column " << d;
  // 30 deg off-axis the wall is 2/cos(30) = 2.31 m away: one more column opens.
  EXPECT_EQ(o[cellIndex(10, 7)], 0);
  EXPECT_EQ(o[cellIndex(10, 8)], 1);
  // Behind and to the sides the floor runs 10 m: every column open.
  for (int row : {30, 60, 90})
    for (int d = 0; d < 12; ++d) EXPECT_EQ(o[cellIndex(row, d)], 0) << "row " << row;
}

TEST(Targets, WallTwoMetresAheadClosesTheOccupancyMask) {
  const sim::Scene scene = wallAhead();
  const sim::Renderer renderer(scene, {1});
  core::CameraRigConfig rig;
  rig.depth.width = rig.depth.height = 64;
  const auto pano = renderer.renderPanorama({0.f, 0.f, 0.f}, 0.0, rig, false, true);
  const auto dist = obstacleDistances(pano.depth, rig, {});
  EXPECT_NEAR(dist[0], 2.0, 2e-3);  // the nearest wall point of row 0 is straight ahead
  const CellMask m = occupancyFromDistances(dist);
  // M = 1 where 0.25 (j+1) <= D: columns 0-6 (<= 1.75 m) free, 8-11 (>= 2.25 m) blocked;
  // column 7 decodes to exactly 2.0 m = D and follows the definition.
  for (int d = 0; d < 7; ++d) EXPECT_EQ(m[cellIndex(0, d)], 1) << d;
  for (int d = 8; d < 12; ++d) EXPECT_EQ(m[cellIndex(0, d)], 0) << d;
  EXPECT_EQ(m[cellIndex(0, 7)], PolarGrid::distanceOfColumn(7) <= dist[0] ? 1 : 0);
  for (int row : {30, 60, 90})
    for (int d = 0; d < 12; ++d) EXPECT_EQ(m[cellIndex(row, d)], 1) << "row " << row;
}

TEST(Targets, FloorPixelsNeverCountAsObstacles) {
  const sim::Scene scene = sim::fixtures::floorScene(20.f);
  const sim::Renderer renderer(scene, {1});
  core::CameraRigConfig rig;
  rig.depth.width = rig.depth.height = 64;
  // Camera 1.25 m up: the floor fills the lower half of every view from 1.25 m outwards.
  const auto pano = renderer.renderPanorama({0.f, 0.f, 0.f}, 0.3, rig, false, true);
  EXPECT_LT(pano.depth[0].at(32, 63), 2.0f);
  const auto dist = obstacleDistances(pano.depth, rig, {});
  for (int a = 0; a < PolarGrid::kRows; ++a) EXPECT_DOUBLE_EQ(dist[a], rig.depth.max_depth_m) << a;
  const CellMask m = occupancyFromDistances(dist);
  EXPECT_EQ(std::count(m.begin(), m.end(), 1), kCells);
}

TEST(Targets, ObstacleFirstMasksAndDrops) {
  Heatmap h = groundTruthHeatmap({0, 0, 0}, 0.0, {at(0, 2.5)}, {});
  CellMask open{};
  Heatmap kept = h;
  EXPECT_TRUE(applyObstacleFirst(kept, open, {}));
  CellMask blocked{};
  for (int d = 5; d < 12; ++d) blocked[cellIndex(0, d)] = 1;  // the peak (0, 9) is behind a wall
  EXPECT_FALSE(applyObstacleFirst(h, blocked, {}));
  EXPECT_EQ(h[cellIndex(0, 9)], 0.f);
}

}  // namespace
}  // namespace smartway::data

namespace smartway::data {
namespace {
// The occupancy mask (and the free-space baseline built on it) covers all 360 deg for any depth
// field of view: the habitat rig's four 90-degree views, all twelve of the OAK-D's 80-degree
// ones. A wall 1 m away all round reads closer than the rig's max depth in every row.
TEST(Targets, OccupancyCoversEveryBearingForAnyFieldOfView) {
  const auto habitat = core::CameraRigConfig{};
  EXPECT_EQ(coveringViews(habitat), (std::vector<int>{0, 3, 6, 9}));
  const auto robot = core::CameraRigConfig::fromConfig(
      core::Config::fromFile("configs/camera/turtlebot4_oakd_pro.yaml").root());
  ASSERT_LT(robot.depth.hfov_deg, 90.0);
  EXPECT_EQ(coveringViews(robot).size(), 12u);
  for (const auto& rig : {habitat, robot}) {
    std::vector<core::ImageF32> wall(static_cast<size_t>(rig.num_views),
                                     core::ImageF32(rig.depth.width, rig.depth.height, 1, 1.0f));
    auto uncovered = [&](const TargetConfig& c) {
      const auto d = obstacleDistances(wall, rig, c);
      return std::count_if(d.begin(), d.end(),
                           [&](double x) { return x >= rig.depth.max_depth_m; });
    };
    EXPECT_EQ(uncovered(TargetConfig{}), 0) << rig.name;
    TargetConfig four;
    four.occupancy_views = {0, 3, 6, 9};
    if (rig.depth.hfov_deg < 90.0)
      EXPECT_GT(uncovered(four), 0) << rig.name;  // the gaps this fixes
  }
}
}  // namespace
}  // namespace smartway::data
