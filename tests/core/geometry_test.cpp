#include "core/geometry.h"

#include <gtest/gtest.h>

namespace smartway::core {
namespace {

TEST(Geometry, YawZeroFacesMinusZ) {
  const Vec3 f = forwardOfYaw(0);
  EXPECT_NEAR(f.x, 0, 1e-6);
  EXPECT_NEAR(f.z, -1, 1e-6);
}

TEST(Geometry, PositiveYawTurnsLeft) {
  const Vec3 f = forwardOfYaw(kPi / 2);  // facing -Z, a left turn faces -X
  EXPECT_NEAR(f.x, -1, 1e-6);
  EXPECT_NEAR(f.z, 0, 1e-6);
}

TEST(Geometry, BearingNinetyIsRight) {
  const Vec3 d = directionOfBearing(0, kPi / 2);
  EXPECT_NEAR(d.x, 1, 1e-6);
  EXPECT_NEAR(d.z, 0, 1e-6);
}

TEST(Geometry, BearingOfVectorInvertsDirection) {
  for (double yaw : {0.0, 0.7, -2.0, 3.0})
    for (double b : {0.0, 0.5, 1.5, 3.0, 5.5}) {
      EXPECT_NEAR(bearingOfVector(yaw, directionOfBearing(yaw, b)), b, 1e-5);
    }
}

TEST(Geometry, WrapPiGivesTheShorterTurn) {
  EXPECT_NEAR(wrapPi(1.5 * kPi), -0.5 * kPi, 1e-12);
  EXPECT_NEAR(wrapPi(-0.25 * kPi), -0.25 * kPi, 1e-12);
  EXPECT_NEAR(wrapPi(kPi), kPi, 1e-12);  // half a turn stays positive: (-pi, pi]
  EXPECT_NEAR(wrapPi(-kPi), kPi, 1e-12);
  EXPECT_NEAR(wrapPi(4 * kPi + 0.1), 0.1, 1e-12);
}

TEST(Geometry, QuaternionYaw) {
  // Rotation of 90 deg about +Y: q = [0, sin 45, 0, cos 45].
  EXPECT_NEAR(yawOfQuaternion(0.70710678, 0.70710678), kPi / 2, 1e-6);
  EXPECT_NEAR(yawOfQuaternion(0, 1), 0, 1e-9);
}

}  // namespace
}  // namespace smartway::core
