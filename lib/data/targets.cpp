#include "data/targets.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/config.h"
#include "sim/navmesh.h"

namespace smartway::data {
using core::PolarGrid;
constexpr int kRows = PolarGrid::kRows, kCols = PolarGrid::kColumns;

TargetConfig TargetConfig::fromConfig(const core::ConfigSection& s) {
  using core::Bounds;
  TargetConfig c;
  c.peak = s.getDouble("peak", c.peak, Bounds::positive());
  c.sigma_rows = s.getDouble("sigma_rows", c.sigma_rows, Bounds::positive());
  c.sigma_columns = s.getDouble("sigma_columns", c.sigma_columns, Bounds::positive());
  c.min_masked_peak = s.getDouble("min_masked_peak", c.min_masked_peak, Bounds::atLeast(0));
  c.cwp_compat = s.getBool("cwp_compat", c.cwp_compat);
  c.occupancy_min_height_m =
      s.getDouble("occupancy_min_height_m", c.occupancy_min_height_m, Bounds::between(0, 5));
  c.occupancy_max_height_m = s.getDouble("occupancy_max_height_m", c.occupancy_max_height_m,
                                         Bounds::between(c.occupancy_min_height_m, 5));
  c.occupancy_views = s.getInts("occupancy_views", c.occupancy_views, Bounds::between(0, 71));
  return c;
}

namespace {
// scipy.ndimage's kernel: radius int(4 sigma + 0.5), weights normalised to sum 1.
std::vector<double> gaussianKernel(double sigma) {
  const int radius = static_cast<int>(4.0 * sigma + 0.5);
  std::vector<double> k(2 * radius + 1);
  double sum = 0;
  for (int i = -radius; i <= radius; ++i)
    sum += k[i + radius] = std::exp(-0.5 * i * i / (sigma * sigma));
  for (auto& w : k) w /= sum;
  return k;
}
}  // namespace

Heatmap blurTargets(const Heatmap& ones, const TargetConfig& config) {
  // The map holds a handful of ones: adding one separable kernel per one is exact (the filter is
  // linear) and ~50x cheaper than convolving all 1440 cells.
  const std::vector<double> row_k = gaussianKernel(config.sigma_rows),
                            col_k = gaussianKernel(config.sigma_columns);
  const int rr = static_cast<int>(row_k.size() / 2), cr = static_cast<int>(col_k.size() / 2);
  std::array<double, kCells> blurred{};
  for (int a = 0; a < kRows; ++a)
    for (int d = 0; d < kCols; ++d) {
      const float w = ones[cellIndex(a, d)];
      if (w == 0.f) continue;
      for (int i = -rr; i <= rr; ++i) {
        const int row = PolarGrid::wrapRow(a + i);  // angle wraps
        const double wr = w * row_k[i + rr];
        for (int c = std::max(0, d - cr); c <= std::min(kCols - 1, d + cr); ++c)  // zero padding
          blurred[cellIndex(row, c)] += wr * col_k[c - d + cr];
      }
    }
  const double peak = *std::max_element(blurred.begin(), blurred.end());
  Heatmap out{};
  if (peak <= 0) return out;
  for (int i = 0; i < kCells; ++i) out[i] = static_cast<float>(config.peak * blurred[i] / peak);
  return out;
}

namespace {
// WZ's target loop: each neighbour in stored order, with its row, column (column 10 for the
// out-of-range ones in compat) and whether the "keep the farther" check lets it through.
struct LoopStep {
  int row;
  std::optional<int> column;
  bool kept;
};
std::vector<LoopStep> targetLoop(const Vec3& source, double yaw,
                                 const std::vector<Vec3>& neighbours, bool compat) {
  std::vector<LoopStep> steps;
  std::array<double, kRows> kept_distance;
  kept_distance.fill(-1.0);
  for (const Vec3& n : neighbours) {
    const Vec3 rel = n - source;
    const double dist = rel.horizontalNorm();
    LoopStep step{PolarGrid::rowOfBearingRad(core::bearingOfVector(yaw, rel)),
                  PolarGrid::columnOfDistance(dist), false};
    if (!step.column && compat) step.column = kCols - 2;   // WZ: index -2 wraps to column 10
    if (step.column && dist >= kept_distance[step.row]) {  // keep the farther neighbour of a row
      kept_distance[step.row] = dist;
      step.kept = true;
    }
    steps.push_back(step);
  }
  return steps;
}
}  // namespace

Heatmap groundTruthHeatmap(const Vec3& source, double yaw, const std::vector<Vec3>& neighbours,
                           const TargetConfig& config) {
  Heatmap ones{};
  std::array<int, kRows> kept_column;
  kept_column.fill(-1);
  for (const auto& step : targetLoop(source, yaw, neighbours, config.cwp_compat)) {
    if (!step.kept) continue;
    if (config.cwp_compat) {
      ones[cellIndex(step.row, *step.column)] = 1.f;  // WZ never clears an earlier, nearer cell
    } else {
      kept_column[step.row] = *step.column;
    }
  }
  if (!config.cwp_compat)
    for (int a = 0; a < kRows; ++a)
      if (kept_column[a] >= 0) ones[cellIndex(a, kept_column[a])] = 1.f;
  return blurTargets(ones, config);
}

std::vector<Vec3> cwpGroundTruthNeighbours(const Vec3& source, double yaw,
                                           const std::vector<Vec3>& neighbours) {
  const auto steps = targetLoop(source, yaw, neighbours, /*compat=*/true);
  std::vector<Vec3> out;
  for (size_t i = 0; i < steps.size(); ++i)
    if (steps[i].kept) out.push_back(neighbours[i]);
  return out;
}

CellMask obstacleMapFromReach(const std::array<double, kRows>& reach_m) {
  CellMask o{};
  for (int a = 0; a < kRows; ++a) {
    const double r = reach_m[a];
    const int open =
        std::isfinite(r)
            ? std::min(kCols, static_cast<int>(std::floor(r / PolarGrid::kColumnStepM)))
            : kCols;
    for (int d = 0; d < kCols; ++d) o[cellIndex(a, d)] = d < open ? 0 : 1;
  }
  return o;
}

std::array<double, kRows> probeReach(const sim::NavMesh& navmesh, const Vec3& source, double yaw) {
  std::array<double, kRows> reach;
  for (int a = 0; a < kRows; ++a) {
    const Vec3 dir = core::directionOfBearing(yaw, PolarGrid::bearingRadOfRow(a));
    Vec3 pos = source;
    reach[a] = std::numeric_limits<double>::infinity();
    for (int step = 0; step < kCols; ++step) {
      const auto r = navmesh.tryStep(pos, pos + dir * static_cast<float>(PolarGrid::kColumnStepM),
                                     /*allow_sliding=*/false);
      pos = r.position;
      if (r.collided) {
        reach[a] = (pos - source).horizontalNorm();
        break;
      }
    }
  }
  return reach;
}

std::array<double, kRows> obstacleDistances(const std::vector<core::ImageF32>& depth_m,
                                            const core::CameraRigConfig& rig,
                                            const TargetConfig& config) {
  std::array<double, kRows> nearest;
  nearest.fill(rig.depth.max_depth_m);
  const double f = rig.depth.focalPx(), cx = rig.depth.cx(), cy = rig.depth.cy();
  const double far = rig.depth.max_depth_m - 1e-4;
  const int w = rig.depth.width;
  // A pixel column has one direction in the horizontal plane: x / z = (u - cx) / f. Its bearing
  // offset and the horizontal distance per metre of z-depth are per column, not per pixel.
  std::vector<double> stretch(w);
  std::vector<double> column_bearing(w);
  for (int u = 0; u < w; ++u) {
    const double slope = (u + 0.5 - cx) / f;
    stretch[u] = std::sqrt(1.0 + slope * slope);
    column_bearing[u] = std::atan(slope);
  }
  for (int view : config.occupancy_views.empty() ? coveringViews(rig) : config.occupancy_views) {
    if (view >= static_cast<int>(depth_m.size())) continue;
    const core::ImageF32& img = depth_m[view];
    const double view_bearing = core::degToRad(rig.viewBearingDeg(view));
    std::vector<int> row_of_column(w);
    for (int u = 0; u < w; ++u)
      row_of_column[u] = PolarGrid::rowOfBearingRad(view_bearing + column_bearing[u]);
    for (int v = 0; v < img.height; ++v) {
      const double ray_y = -(v + 0.5 - cy) / f;
      const float* line = &img.at(0, v);
      for (int u = 0; u < w; ++u) {
        const double z = line[u];
        if (!(z > 0) || z >= far) continue;  // no return: nothing to collide with
        const double height = rig.camera_height_m + ray_y * z;
        if (height < config.occupancy_min_height_m || height > config.occupancy_max_height_m)
          continue;
        double& best = nearest[row_of_column[u]];
        best = std::min(best, z * stretch[u]);
      }
    }
  }
  return nearest;
}

std::vector<int> coveringViews(const core::CameraRigConfig& rig) {
  const int n = rig.num_views;
  std::vector<int> views;
  if (n % 4 == 0 && rig.depth.hfov_deg >= 90.0 - 1e-9) {
    for (int k = 0; k < 4; ++k) views.push_back(k * n / 4);
  } else {
    for (int k = 0; k < n; ++k) views.push_back(k);
  }
  return views;
}

CellMask occupancyFromDistances(const std::array<double, kRows>& distances_m) {
  CellMask m{};
  for (int a = 0; a < kRows; ++a)
    for (int d = 0; d < kCols; ++d)
      m[cellIndex(a, d)] = PolarGrid::distanceOfColumn(d) <= distances_m[a] ? 1 : 0;
  return m;
}

bool applyObstacleFirst(Heatmap& target, const CellMask& obstacle, const TargetConfig& config) {
  float peak = 0;
  for (int i = 0; i < kCells; ++i) {
    if (obstacle[i]) target[i] = 0.f;
    peak = std::max(peak, target[i]);
  }
  return peak >= config.min_masked_peak;
}

}  // namespace smartway::data
