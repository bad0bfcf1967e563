#include "eval/vln_metrics.h"

#include <algorithm>
#include <array>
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
// fastdtw works on float64 arrays (np.asanyarray(x, dtype='float')): halving averages in double.
using Point = std::array<double, 3>;
using Cell = std::pair<int, int>;
constexpr double kInf = std::numeric_limits<double>::infinity();

double distance(const Point& a, const Point& b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

std::vector<Point> points(const std::vector<core::Vec3>& v) {
  std::vector<Point> out;
  out.reserve(v.size());
  for (const auto& p : v) out.push_back({p.x, p.y, p.z});
  return out;
}

// __reduce_by_half of both files: pairs averaged, an odd last point dropped.
std::vector<Point> halve(const std::vector<Point>& x) {
  std::vector<Point> out;
  for (size_t i = 0; i + 1 < x.size(); i += 2)
    out.push_back(
        {(x[i][0] + x[i + 1][0]) / 2, (x[i][1] + x[i + 1][1]) / 2, (x[i][2] + x[i + 1][2]) / 2});
  return out;
}

// ---- fastdtw.py (pure Python) ----
// __dtw: cells (i, j) of `window` (sorted by i, then j; null = all), the rest infinite; min() over
// (up, left, diagonal) keeps the first of equal costs.
DtwResult pyDtw(const std::vector<Point>& a, const std::vector<Point>& b,
                const std::vector<Cell>* window) {
  const int n = static_cast<int>(a.size()), m = static_cast<int>(b.size());
  std::vector<double> cost(static_cast<size_t>(n + 1) * (m + 1), kInf);
  std::vector<uint8_t> from(cost.size(), 0);
  auto at = [&](int i, int j) -> size_t { return static_cast<size_t>(i) * (m + 1) + j; };
  cost[at(0, 0)] = 0;
  auto relax = [&](int i, int j) {
    const double d = distance(a[i - 1], b[j - 1]);
    const double up = cost[at(i - 1, j)] + d, left = cost[at(i, j - 1)] + d,
                 diag = cost[at(i - 1, j - 1)] + d;
    double best = up;
    uint8_t dir = 0;
    if (left < best) {
      best = left;
      dir = 1;
    }
    if (diag < best) {
      best = diag;
      dir = 2;
    }
    cost[at(i, j)] = best;
    from[at(i, j)] = dir;
  };
  if (!window) {
    for (int i = 1; i <= n; ++i)
      for (int j = 1; j <= m; ++j) relax(i, j);
  } else {
    for (const auto& [i, j] : *window) relax(i + 1, j + 1);
  }
  DtwResult r{cost[at(n, m)], {}};
  for (int i = n, j = m; i > 0 && j > 0;) {  // the origin (0, 0) ends it, as in Python
    r.path.push_back({i - 1, j - 1});
    const uint8_t dir = from[at(i, j)];
    if (dir == 0)
      --i;
    else if (dir == 1)
      --j;
    else {
      --i;
      --j;
    }
  }
  std::reverse(r.path.begin(), r.path.end());
  return r;
}

// __expand_window: the coarse path widened by `radius` in a set, each cell made 2 x 2, then per
// row the first run of window cells from where the previous row's run began.
std::vector<Cell> pyExpandWindow(const std::vector<Cell>& path, int n, int m, int radius) {
  std::set<Cell> widened(path.begin(), path.end());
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
    start_j = std::max(new_start, 0);  // Python would fail on a row without cells; none occurs
  }
  return window;
}

DtwResult pyFastDtw(const std::vector<Point>& a, const std::vector<Point>& b, int radius) {
  const size_t min_size = static_cast<size_t>(radius) + 2;
  if (a.size() < min_size || b.size() < min_size) return pyDtw(a, b, nullptr);
  const auto coarse = pyFastDtw(halve(a), halve(b), radius);
  const auto window =
      pyExpandWindow(coarse.path, static_cast<int>(a.size()), static_cast<int>(b.size()), radius);
  return pyDtw(a, b, &window);
}

// ---- _fastdtw.pyx (the compiled extension) ----
// A window cell and the cost-table slots of its neighbours (slot 0 is the origin; cell k's own
// slot is k + 1; -1: none).
struct WindowCell {
  int x, y, left, up, corner;
};

// __dtw: a strictly cheaper `up` wins, else `left` when strictly cheaper than the corner, else
// the corner: equal costs go to the diagonal, then left.
DtwResult cyDtw(const std::vector<Point>& a, const std::vector<Point>& b,
                const std::vector<WindowCell>& window) {
  struct Slot {
    double cost;
    int prev;
  };
  std::vector<Slot> cost(window.size() + 1, {kInf, -1});
  cost[0] = {0, -1};
  auto value = [&](int slot) { return slot != -1 ? cost[static_cast<size_t>(slot)].cost : kInf; };
  for (size_t k = 0; k < window.size(); ++k) {
    const auto& w = window[k];
    const double dt = distance(a[static_cast<size_t>(w.x)], b[static_cast<size_t>(w.y)]);
    const double left = value(w.left), up = value(w.up), corner = value(w.corner);
    if (up < left && up < corner)
      cost[k + 1] = {up + dt, w.up};
    else if (left < corner)
      cost[k + 1] = {left + dt, w.left};
    else
      cost[k + 1] = {corner + dt, w.corner};
  }
  DtwResult r{cost.back().cost, {}};
  for (int slot = static_cast<int>(window.size()); slot > 0;) {
    const auto& w = window[static_cast<size_t>(slot - 1)];
    r.path.push_back({w.x, w.y});
    slot = cost[static_cast<size_t>(slot)].prev;
  }
  std::reverse(r.path.begin(), r.path.end());
  return r;
}

// dtw(): the full table as a window, row by row.
std::vector<WindowCell> cyFullWindow(int n, int m) {
  std::vector<WindowCell> window;
  window.reserve(static_cast<size_t>(n) * m);
  int idx = 0;
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < m; ++y, ++idx) {
      WindowCell w{x, y, -1, -1, 0};
      if (x != 0 || y != 0) {
        w.left = (y == 0 && x > 0) ? -1 : idx;
        w.up = (x == 0 && y > 0) ? -1 : idx - m + 1;
        w.corner = (w.left == -1 || w.up == -1) ? -1 : w.up - 1;
        if (w.left == 0) w.left = -1;
      }
      window.push_back(w);
    }
  return window;
}

// __expand_window: per coarse row the path's lowest and highest column, widened by `radius`
// (rows past the path's end copy the last one), doubled, then written out row by row.
std::vector<WindowCell> cyExpandWindow(const std::vector<Cell>& path, int n, int m, int radius) {
  struct LowHigh {
    int low = 0, high = 0;
  };
  const int max_x = path.back().first, max_y = path.back().second;
  std::vector<LowHigh> bounds1(static_cast<size_t>(max_x) + 1);
  int prev_y = 0, cur_x = -1;
  for (const auto& [x, y] : path) {
    if (x != cur_x) {
      cur_x = x;
      bounds1[static_cast<size_t>(x)].low = y;
      if (cur_x > 0) bounds1[static_cast<size_t>(x) - 1].high = prev_y;
    }
    prev_y = y;
  }
  bounds1[static_cast<size_t>(max_x)].high = prev_y;

  const int len2 = max_x + radius + 1;
  std::vector<LowHigh> bounds2(static_cast<size_t>(len2));
  for (int x = 0; x <= max_x; ++x) {
    bounds2[static_cast<size_t>(x)].low =
        std::max(0, bounds1[static_cast<size_t>(std::max(0, x - radius))].low - radius);
    bounds2[static_cast<size_t>(x)].high = std::min(
        max_y + radius, bounds1[static_cast<size_t>(std::min(max_x, x + radius))].high + radius);
  }
  for (int x = max_x + 1; x < len2; ++x)
    bounds2[static_cast<size_t>(x)] = bounds2[static_cast<size_t>(x) - 1];

  const int len3 = std::min(n, 2 * len2);
  std::vector<LowHigh> bounds3(static_cast<size_t>(len3));
  for (int x = 0; x < len2; ++x)
    for (int row : {2 * x, 2 * x + 1})
      if (row < n && row < len3)
        bounds3[static_cast<size_t>(row)] = {
            2 * bounds2[static_cast<size_t>(x)].low,
            std::min(m - 1, 2 * bounds2[static_cast<size_t>(x)].high + 1)};

  std::vector<WindowCell> window;
  int idx = 0;
  for (int x = 0; x < len3; ++x) {
    const LowHigh& row = bounds3[static_cast<size_t>(x)];
    for (int y = row.low; y <= row.high; ++y, ++idx) {
      WindowCell w{x, y, -1, -1, 0};
      if (x != 0 || y != 0) {
        w.left = y == row.low ? -1 : idx;
        const LowHigh* above = x > 0 ? &bounds3[static_cast<size_t>(x) - 1] : nullptr;
        if (!above || y > above->high) {
          w.up = -1;
        } else {
          w.up = idx - (std::min(m - 1, above->high) - row.low + 1) + 1;
          if (w.up == 0) w.up = -1;
        }
        w.corner = (!above || y < above->low + 1 || y > above->high) ? -1 : w.up - 1;
      }
      window.push_back(w);
    }
  }
  return window;
}

DtwResult cyFastDtw(const std::vector<Point>& a, const std::vector<Point>& b, int radius) {
  const size_t min_size = static_cast<size_t>(radius) + 2;
  if (a.size() < min_size || b.size() < min_size)
    return cyDtw(a, b, cyFullWindow(static_cast<int>(a.size()), static_cast<int>(b.size())));
  const auto coarse = cyFastDtw(halve(a), halve(b), radius);
  return cyDtw(
      a, b,
      cyExpandWindow(coarse.path, static_cast<int>(a.size()), static_cast<int>(b.size()), radius));
}
}  // namespace

DtwResult fastDtw(const std::vector<core::Vec3>& a, const std::vector<core::Vec3>& b,
                  DtwMethod variant, int radius) {
  if (variant == DtwMethod::kExact) throw std::logic_error("fastDtw: kExact is dtwDistance");
  if (a.empty() || b.empty()) return {kInf, {}};
  radius = std::max(0, radius);
  return variant == DtwMethod::kFastdtw ? cyFastDtw(points(a), points(b), radius)
                                        : pyFastDtw(points(a), points(b), radius);
}

double dtwDistanceBy(const std::vector<core::Vec3>& a, const std::vector<core::Vec3>& b,
                     DtwMethod method) {
  return method == DtwMethod::kExact ? dtwDistance(a, b) : fastDtw(a, b, method).distance;
}

VlnEpisodeMetrics vlnEpisodeMetrics(const VlnEpisodeInput& in, const MetricRules& rules) {
  if (in.path.empty()) throw std::logic_error("vlnEpisodeMetrics: empty path");
  if (in.distance_to_goal.size() != in.path.size())
    throw std::logic_error("vlnEpisodeMetrics: one geodesic distance per path position expected");
  VlnEpisodeMetrics m;
  for (size_t i = 1; i < in.path.size(); ++i) m.tl += distance(in.path[i], in.path[i - 1]);
  m.ne = in.distance_to_goal.back();
  auto inside = [&](double d) {
    return rules.inclusive ? d <= in.success_radius : d < in.success_radius;
  };
  if (rules.endpoints_only) {
    m.oracle_success = inside(in.distance_to_goal.front());
    for (int k : in.move_ends) {
      if (k < 0 || k >= static_cast<int>(in.path.size()))
        throw std::logic_error("vlnEpisodeMetrics: move end off the path");
      m.oracle_success = m.oracle_success || inside(in.distance_to_goal[static_cast<size_t>(k)]);
    }
  } else {
    for (double d : in.distance_to_goal) m.oracle_success = m.oracle_success || inside(d);
  }
  m.success = inside(m.ne) && (in.stop_called || !rules.success_needs_stop);
  if (m.success) m.spl = in.start_distance / std::max({in.start_distance, m.tl, 1e-12});
  if (!in.reference.empty()) {
    std::vector<core::Vec3> path;
    if (rules.dtw_drop_repeats) {
      for (const auto& p : in.path)
        if (path.empty() || !(p.x == path.back().x && p.y == path.back().y && p.z == path.back().z))
          path.push_back(p);
    }
    const double d =
        dtwDistanceBy(rules.dtw_drop_repeats ? path : in.path, in.reference, rules.dtw);
    // 3.0: the task's SUCCESS_DISTANCE (vlnce_task.yaml:25), as SmartWay-Code
    // base_il_trainer.py:559 and VLN-CE measures.py:287-290 divide by it; kept at 3.0 for the
    // robot's 2 m radius (ours).
    m.ndtw = std::exp(-d / (static_cast<double>(in.reference.size()) * 3.0));
  }
  m.sdtw = m.success ? m.ndtw : 0.0;
  m.collisions = in.collided_steps;
  m.steps_taken = in.steps_taken;
  m.collision_rate =
      in.forward_steps > 0 ? static_cast<double>(in.collided_steps) / in.forward_steps : 0.0;
  return m;
}

int stepsTaken(Protocol protocol, int actions, int moves, bool stop_called) {
  return protocol == Protocol::kVlnce ? actions : moves + (stop_called ? 1 : 0);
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
  sum_.steps_taken += e.steps_taken;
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
  m.steps_taken = sum_.steps_taken / n;
  return m;
}

std::string failedEpisodesText(int64_t failed, int64_t finished) {
  return std::to_string(failed) + " of " + std::to_string(failed + finished) +
         " episodes failed and are left out";
}

}  // namespace smartway::eval
