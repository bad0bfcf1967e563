#include "eval/vln_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <utility>

namespace smartway::eval {

namespace {
// Point distances in double: a path of hundreds of sub-steps sums them.
double distance(const core::Vec3& a, const core::Vec3& b) {
  const double dx = double(a.x) - b.x, dy = double(a.y) - b.y, dz = double(a.z) - b.z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}
}  // namespace

double dtwDistance(const std::vector<core::Vec3>& a, const std::vector<core::Vec3>& b) {
  const double inf = std::numeric_limits<double>::infinity();
  if (a.empty() || b.empty()) return inf;
  // Two rows of the (|a|+1) x (|b|+1) table: O(|a| |b|) time, O(|b|) memory.
  std::vector<double> prev(b.size() + 1, inf), cur(b.size() + 1, inf);
  prev[0] = 0;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = inf;
    for (size_t j = 1; j <= b.size(); ++j) {
      const double cost = distance(a[i - 1], b[j - 1]);
      cur[j] = cost + std::min({prev[j], cur[j - 1], prev[j - 1]});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

namespace {
using Cell = std::pair<int, int>;

// DTW restricted to `window` (cells (i, j), sorted by i then j; empty = the full table); returns
// the distance and the warping path. Ties go to (i-1, j), then (i, j-1), then (i-1, j-1), as the
// fastdtw package's min() over that tuple order does.
std::pair<double, std::vector<Cell>> windowedDtw(const std::vector<core::Vec3>& a, const std::vector<core::Vec3>& b,
                                                 const std::vector<Cell>& window) {
  const double inf = std::numeric_limits<double>::infinity();
  const int n = static_cast<int>(a.size()), m = static_cast<int>(b.size());
  // (n+1) x (m+1) tables; cells outside the window stay infinite.
  std::vector<double> cost(static_cast<size_t>(n + 1) * (m + 1), inf);
  std::vector<uint8_t> from(cost.size(), 0);
  auto at = [&](int i, int j) -> size_t { return static_cast<size_t>(i) * (m + 1) + j; };
  cost[at(0, 0)] = 0;
  auto relax = [&](int i, int j) {
    const double d = distance(a[i - 1], b[j - 1]);
    const double up = cost[at(i - 1, j)], left = cost[at(i, j - 1)], diag = cost[at(i - 1, j - 1)];
    double best = up;
    uint8_t dir = 0;
    if (left < best) best = left, dir = 1;
    if (diag < best) best = diag, dir = 2;
    cost[at(i, j)] = best + d;
    from[at(i, j)] = dir;
  };
  if (window.empty()) {
    for (int i = 1; i <= n; ++i)
      for (int j = 1; j <= m; ++j) relax(i, j);
  } else {
    for (const auto& [i, j] : window) relax(i + 1, j + 1);
  }
  std::vector<Cell> path;
  int i = n, j = m;
  while (i > 0 || j > 0) {
    path.push_back({i - 1, j - 1});
    const uint8_t dir = from[at(i, j)];
    if (dir == 0) --i;
    else if (dir == 1) --j;
    else --i, --j;
    if (i < 0 || j < 0) break;
  }
  std::reverse(path.begin(), path.end());
  return {cost[at(n, m)], path};
}

std::vector<core::Vec3> halve(const std::vector<core::Vec3>& x) {
  std::vector<core::Vec3> out;
  for (size_t i = 0; i + 1 < x.size(); i += 2) out.push_back((x[i] + x[i + 1]) * 0.5f);
  return out;
}

// The coarse path's cells widened by `radius`, projected to the finer level (2x2 each), then
// per row the first contiguous run of columns from where the previous row's run began.
std::vector<Cell> expandWindow(const std::vector<Cell>& path, int n, int m, int radius) {
  std::set<Cell> widened;
  for (const auto& [i, j] : path)
    for (int di = -radius; di <= radius; ++di)
      for (int dj = -radius; dj <= radius; ++dj) widened.insert({i + di, j + dj});
  std::set<Cell> fine;
  for (const auto& [i, j] : widened)
    for (int di = 0; di < 2; ++di)
      for (int dj = 0; dj < 2; ++dj) fine.insert({2 * i + di, 2 * j + dj});
  std::vector<Cell> window;
  int start_j = 0;
  for (int i = 0; i < n; ++i) {
    int new_start = -1;
    for (int j = start_j; j < m; ++j) {
      if (fine.count({i, j})) {
        window.push_back({i, j});
        if (new_start < 0) new_start = j;
      } else if (new_start >= 0) {
        break;
      }
    }
    if (new_start >= 0) start_j = new_start;
  }
  return window;
}

std::pair<double, std::vector<Cell>> fastDtw(const std::vector<core::Vec3>& a, const std::vector<core::Vec3>& b, int radius) {
  const size_t min_size = static_cast<size_t>(radius) + 2;
  if (a.size() < min_size || b.size() < min_size) return windowedDtw(a, b, {});
  const auto coarse = fastDtw(halve(a), halve(b), radius);
  return windowedDtw(a, b, expandWindow(coarse.second, static_cast<int>(a.size()), static_cast<int>(b.size()), radius));
}
}  // namespace

double fastDtwDistance(const std::vector<core::Vec3>& a, const std::vector<core::Vec3>& b, int radius) {
  if (a.empty() || b.empty()) return std::numeric_limits<double>::infinity();
  return fastDtw(a, b, std::max(0, radius)).first;
}

VlnEpisodeMetrics vlnEpisodeMetrics(const VlnEpisodeInput& in, SuccessRule rule) {
  if (in.path.empty()) throw std::logic_error("vlnEpisodeMetrics: empty path");
  if (in.distance_to_goal.size() != in.path.size())
    throw std::logic_error("vlnEpisodeMetrics: one geodesic distance per path position expected");
  VlnEpisodeMetrics m;
  for (size_t i = 1; i < in.path.size(); ++i) m.tl += distance(in.path[i], in.path[i - 1]);
  m.ne = in.distance_to_goal.back();
  for (double d : in.distance_to_goal) m.oracle_success = m.oracle_success || d < in.success_radius;
  m.success = rule == SuccessRule::kStopInside ? in.stop_called && m.ne < in.success_radius : m.ne <= in.success_radius;
  if (m.success) m.spl = in.start_distance / std::max({in.start_distance, m.tl, 1e-12});
  if (!in.reference.empty())
    m.ndtw = std::exp(-(in.dtw == DtwMethod::kFast ? fastDtwDistance(in.path, in.reference) : dtwDistance(in.path, in.reference)) /
                      (static_cast<double>(in.reference.size()) * 3.0));
  m.sdtw = m.success ? m.ndtw : 0.0;
  m.collisions = in.collided_steps;
  m.collision_rate = in.forward_steps > 0 ? static_cast<double>(in.collided_steps) / in.forward_steps : 0.0;
  return m;
}

void VlnMetricsAccumulator::add(const VlnEpisodeMetrics& e) {
  sum_.tl += e.tl;
  sum_.ne += e.ne;
  sum_.osr += e.oracle_success;
  sum_.sr += e.success;
  sum_.spl += e.spl;
  sum_.ndtw += e.ndtw;
  sum_.sdtw += e.sdtw;
  sum_.collisions += e.collision_rate;
  sum_.collision_count += e.collisions;
  ++sum_.num_episodes;
}

VlnMetrics VlnMetricsAccumulator::result() const {
  VlnMetrics m;
  m.num_episodes = sum_.num_episodes;
  if (m.num_episodes == 0) return m;
  const double n = static_cast<double>(m.num_episodes);
  m.tl = sum_.tl / n;
  m.ne = sum_.ne / n;
  m.osr = 100 * sum_.osr / n;
  m.sr = 100 * sum_.sr / n;
  m.spl = 100 * sum_.spl / n;
  m.ndtw = 100 * sum_.ndtw / n;
  m.sdtw = 100 * sum_.sdtw / n;
  m.collisions = 100 * sum_.collisions / n;
  m.collision_count = sum_.collision_count / n;
  return m;
}

}  // namespace smartway::eval
