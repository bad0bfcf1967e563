#include "core/polar_grid.h"

#include <gtest/gtest.h>

namespace smartway::core {
namespace {

TEST(PolarGrid, ForwardIsRowZero) { EXPECT_EQ(PolarGrid::rowOfBearingDeg(0.0), 0); }
TEST(PolarGrid, NinetyRightIsRowThirty) { EXPECT_EQ(PolarGrid::rowOfBearingDeg(90.0), 30); }
TEST(PolarGrid, BehindIsRowSixty) { EXPECT_EQ(PolarGrid::rowOfBearingDeg(180.0), 60); }
TEST(PolarGrid, NinetyLeftIsRowNinety) { EXPECT_EQ(PolarGrid::rowOfBearingDeg(270.0), 90); }
TEST(PolarGrid, ThreeFiftyNineWrapsToRowZero) { EXPECT_EQ(PolarGrid::rowOfBearingDeg(359.0), 0); }
TEST(PolarGrid, NegativeBearingWraps) { EXPECT_EQ(PolarGrid::rowOfBearingDeg(-3.0), 119); }
TEST(PolarGrid, FullTurnWraps) { EXPECT_EQ(PolarGrid::rowOfBearingDeg(720.0 + 6.0), 2); }

TEST(PolarGrid, RowBinEdgesAreHalfOpen) {
  EXPECT_EQ(PolarGrid::rowOfBearingDeg(4.49), 1);
  EXPECT_EQ(PolarGrid::rowOfBearingDeg(4.5), 2);  // 3a + 1.5 belongs to the next row
  EXPECT_EQ(PolarGrid::rowOfBearingDeg(1.5), 1);
  EXPECT_EQ(PolarGrid::rowOfBearingDeg(-1.5), 0);  // 3a - 1.5 belongs to row a
  EXPECT_EQ(PolarGrid::rowOfBearingDeg(-1.51), 119);
}

TEST(PolarGrid, ColumnOfDistance) {
  EXPECT_EQ(PolarGrid::columnOfDistance(3.1), 11);
  EXPECT_EQ(PolarGrid::columnOfDistance(0.25), 0);
  EXPECT_EQ(PolarGrid::columnOfDistance(0.49), 0);
  EXPECT_EQ(PolarGrid::columnOfDistance(0.5), 1);
  EXPECT_EQ(PolarGrid::columnOfDistance(1.5), 5);
  EXPECT_EQ(PolarGrid::columnOfDistance(3.2499), 11);
}

TEST(PolarGrid, OutOfRangeDistancesHaveNoColumn) {
  EXPECT_FALSE(PolarGrid::columnOfDistance(0.24).has_value());
  EXPECT_FALSE(PolarGrid::columnOfDistance(0.0).has_value());
  EXPECT_FALSE(PolarGrid::columnOfDistance(3.25).has_value());
  EXPECT_FALSE(PolarGrid::columnOfDistance(7.0).has_value());
  EXPECT_FALSE(PolarGrid::columnOfDistance(-1.0).has_value());
}

TEST(PolarGrid, DecodingIsTheNearBinEdge) {
  EXPECT_DOUBLE_EQ(PolarGrid::distanceOfColumn(0), 0.25);
  EXPECT_DOUBLE_EQ(PolarGrid::distanceOfColumn(11), 3.0);
  EXPECT_DOUBLE_EQ(PolarGrid::bearingDegOfRow(30), 90.0);
  EXPECT_DOUBLE_EQ(PolarGrid::bearingDegOfRow(-1), 357.0);
  for (int d = 0; d < PolarGrid::kColumns; ++d)
    EXPECT_EQ(PolarGrid::columnOfDistance(PolarGrid::distanceOfColumn(d) + 0.01), d);
  for (int a = 0; a < PolarGrid::kRows; ++a)
    EXPECT_EQ(PolarGrid::rowOfBearingDeg(PolarGrid::bearingDegOfRow(a)), a);
}

TEST(PolarGrid, NavigationAngleIsCounterClockwise) {
  EXPECT_NEAR(PolarGrid::navigationAngleOfRow(30), 1.5 * 3.14159265358979, 1e-9);  // right
  EXPECT_NEAR(PolarGrid::navigationAngleOfRow(90), 0.5 * 3.14159265358979, 1e-9);  // left
}

TEST(PolarGrid, ViewSectors) {
  EXPECT_EQ(PolarGrid::viewOfRow(0), 0);
  EXPECT_EQ(PolarGrid::viewOfRow(4), 0);
  EXPECT_EQ(PolarGrid::viewOfRow(5), 1);
  EXPECT_EQ(PolarGrid::viewOfRow(115), 0);
  EXPECT_EQ(PolarGrid::viewOfRow(114), 11);
  EXPECT_EQ(PolarGrid::viewOfRow(30), 3);
  EXPECT_EQ(PolarGrid::firstRowOfView(0), 115);
  EXPECT_EQ(PolarGrid::firstRowOfView(3), 25);
  for (int k = 0; k < PolarGrid::kViews; ++k)
    for (int i = 0; i < PolarGrid::kRowsPerView; ++i)
      EXPECT_EQ(PolarGrid::viewOfRow(PolarGrid::firstRowOfView(k) + i), k);
}

}  // namespace
}  // namespace smartway::core
