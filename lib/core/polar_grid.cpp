#include "core/polar_grid.h"

#include <cmath>

#include "core/geometry.h"

namespace smartway::core {

int PolarGrid::rowOfBearingDeg(double bearing_deg) {
  // floor(x + 0.5) rather than std::round: the bin edge 3a + 1.5 belongs to row a + 1, and a
  // negative bearing must round the same way as its positive equivalent.
  const double r = std::floor(bearing_deg / kRowStepDeg + 0.5);
  return wrapRow(static_cast<int>(std::fmod(r, kRows)));
}

int PolarGrid::rowOfBearingRad(double bearing_rad) {
  return rowOfBearingDeg(radToDeg(bearing_rad));
}

std::optional<int> PolarGrid::columnOfDistance(double distance_m) {
  if (!(distance_m >= kMinDistanceM) || !(distance_m < kMaxDistanceM)) return std::nullopt;
  const int d = static_cast<int>(std::floor(distance_m / kColumnStepM)) - 1;
  if (d < 0 || d >= kColumns) return std::nullopt;
  return d;
}

double PolarGrid::bearingRadOfRow(int row) { return degToRad(bearingDegOfRow(row)); }

double PolarGrid::navigationAngleOfRow(int row) { return 2 * kPi - wrapRow(row) * 2 * kPi / kRows; }

}  // namespace smartway::core
