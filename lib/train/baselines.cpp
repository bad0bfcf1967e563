#include "train/baselines.h"

#include <algorithm>
#include <cmath>

namespace smartway::train {
using core::PolarGrid;

core::Heatmap uniformPriorMap(int k) {
  core::Heatmap m{};
  const int column = *PolarGrid::columnOfDistance(2.0);
  for (int i = 0; i < k; ++i) m[core::cellIndex(i * PolarGrid::kRows / k, column)] = 1.f;
  return m;
}

core::Heatmap freeSpaceMap(const data::WaypointSample& sample, const core::CameraRigConfig& rig, int k) {
  std::vector<core::ImageF32> metric = sample.depth;
  for (auto& d : metric)
    for (auto& z : d.data) z = rig.depth.decode(z);
  auto free = data::obstacleDistances(metric, rig, data::TargetConfig{});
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

}  // namespace smartway::train
