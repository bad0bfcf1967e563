#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// World frame and heading conventions, in one place (docs/reference.md section 1).
//
// World: habitat convention, Y up, metres. An agent with yaw 0 faces -Z; +X is to its right.
// Yaw: rotation about +Y in radians, counter-clockwise seen from above (positive turns LEFT),
//      exactly the angle of the [x, y, z, w] quaternions in episode files.
// Bearing: an angle relative to the agent's forward direction, CLOCKWISE seen from above
//      (positive is to the RIGHT), as the panorama views and heatmap rows count.
// A bearing b seen by an agent with yaw h points along world yaw h - b.
#include <cmath>

namespace smartway::core {

inline constexpr double kPi = 3.14159265358979323846;
inline double degToRad(double deg) { return deg * kPi / 180.0; }
inline double radToDeg(double rad) { return rad * 180.0 / kPi; }

struct Vec3 {
  float x = 0, y = 0, z = 0;
  Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  Vec3 operator*(float s) const { return {x * s, y * s, z * s}; }
  bool operator==(const Vec3& o) const { return x == o.x && y == o.y && z == o.z; }
  float dot(const Vec3& o) const { return x * o.x + y * o.y + z * o.z; }
  Vec3 cross(const Vec3& o) const {
    return {y * o.z - z * o.y, z * o.x - x * o.z, x * o.y - y * o.x};
  }
  float norm() const { return std::sqrt(dot(*this)); }
  /// Length in the horizontal x-z plane (the plane of every waypoint metric).
  float horizontalNorm() const { return std::sqrt(x * x + z * z); }
};

/// Unit vector an agent with `yaw` faces (habitat: yaw 0 -> -Z).
inline Vec3 forwardOfYaw(double yaw) {
  return {static_cast<float>(-std::sin(yaw)), 0.f, static_cast<float>(-std::cos(yaw))};
}

/// World direction of a clockwise `bearing` seen from an agent with `yaw` (both radians).
inline Vec3 directionOfBearing(double yaw, double bearing) { return forwardOfYaw(yaw - bearing); }

/// Clockwise bearing (radians, in [0, 2pi)) of the horizontal vector `v` seen from `yaw`.
inline double bearingOfVector(double yaw, const Vec3& v) {
  const double world_yaw = std::atan2(-v.x, -v.z);  // inverse of forwardOfYaw
  double b = yaw - world_yaw;
  b = std::fmod(b, 2 * kPi);
  return b < 0 ? b + 2 * kPi : b;
}

/// Yaw of a rotation about +Y given as an [x, y, z, w] quaternion.
inline double yawOfQuaternion(double qy, double qw) { return 2.0 * std::atan2(qy, qw); }

/// Wraps an angle to [0, 2pi).
inline double wrapTwoPi(double a) {
  a = std::fmod(a, 2 * kPi);
  return a < 0 ? a + 2 * kPi : a;
}
/// Wraps an angle to (-pi, pi]: a bearing as the shorter turn (positive right for bearings).
inline double wrapPi(double a) {
  a = wrapTwoPi(a);
  return a > kPi ? a - 2 * kPi : a;
}

}  // namespace smartway::core
