#include "data/baselines.h"

#include <algorithm>
#include <cmath>

#include "data/targets.h"

namespace smartway::data {
using core::PolarGrid;

core::Heatmap uniformPriorMap(int k) {
  core::Heatmap m{};
  const int column = *PolarGrid::columnOfDistance(2.0);
  for (int i = 0; i < k; ++i) m[core::cellIndex(i * PolarGrid::kRows / k, column)] = 1.f;
  return m;
}

std::vector<core::ImageF32> decodeDepthViews(std::vector<core::ImageF32> views,
                                             const core::DepthSpec& spec) {
  for (auto& d : views)
    for (auto& z : d.data) z = spec.decode(z);
  return views;
}

core::Heatmap freeSpaceMap(const std::vector<core::ImageF32>& metric_depth,
                           const core::CameraRigConfig& rig, int k) {
  auto free = obstacleDistances(metric_depth, rig, TargetConfig{});
  core::Heatmap m{};
  for (int pick = 0; pick < k; ++pick) {
    const int row = static_cast<int>(std::max_element(free.begin(), free.end()) - free.begin());
    if (free[row] < 0) break;
    const double dist = std::clamp(free[row] - 0.5, PolarGrid::kMinDistanceM, 3.0);
    m[core::cellIndex(row, *PolarGrid::columnOfDistance(dist))] = 1.f;
    for (int d = -5; d <= 5; ++d) free[PolarGrid::wrapRow(row + d)] = -1.0;
  }
  return m;
}

}  // namespace smartway::data
