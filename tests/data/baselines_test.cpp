#include "data/baselines.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace smartway::data {
namespace {
using core::PolarGrid;

TEST(Baselines, UniformPriorIsEvenlySpacedAtTwoMetres) {
  const auto m = uniformPriorMap(5);
  EXPECT_EQ(std::count(m.begin(), m.end(), 1.f), 5);
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(m[core::cellIndex(i * 24, *PolarGrid::columnOfDistance(2.0))], 1.f);
}

TEST(Baselines, FreeSpacePicksTheOpenSideShortOfTheObstacle) {
  // Depth views with a wall 1.0 m ahead in every view but view 3 (90 deg right): open there.
  core::CameraRigConfig rig;
  rig.depth.width = rig.depth.height = 64;
  std::vector<core::ImageF32> depth(12, core::ImageF32(64, 64, 1, 1.0f));
  depth[3] = core::ImageF32(64, 64, 1, 10.0f);
  const auto m = freeSpaceMap(depth, rig, 1);
  ASSERT_EQ(std::count(m.begin(), m.end(), 1.f), 1);
  const int cell = static_cast<int>(std::find(m.begin(), m.end(), 1.f) - m.begin());
  // Inside view 3's sector (45-135 deg right, rows 15-45): a flat far wall is farthest at its edge.
  EXPECT_GE(cell / PolarGrid::kColumns, 15);
  EXPECT_LE(cell / PolarGrid::kColumns, 45);
  EXPECT_EQ(cell % PolarGrid::kColumns, *PolarGrid::columnOfDistance(3.0));  // capped at 3.0 m
  // decodeDepthViews undoes the rig's normalisation.
  std::vector<core::ImageF32> stored(1, core::ImageF32(2, 2, 1, 0.5f));
  EXPECT_FLOAT_EQ(decodeDepthViews(stored, rig.depth)[0].data[0], 5.0f);
}

}  // namespace
}  // namespace smartway::data
