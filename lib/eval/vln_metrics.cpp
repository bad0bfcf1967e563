#include "eval/vln_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace smartway::eval {

double dtwDistance(const std::vector<core::Vec3>& a, const std::vector<core::Vec3>& b) {
  const double inf = std::numeric_limits<double>::infinity();
  if (a.empty() || b.empty()) return inf;
  // Two rows of the (|a|+1) x (|b|+1) table: O(|a| |b|) time, O(|b|) memory.
  std::vector<double> prev(b.size() + 1, inf), cur(b.size() + 1, inf);
  prev[0] = 0;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = inf;
    for (size_t j = 1; j <= b.size(); ++j) {
      const double cost = (a[i - 1] - b[j - 1]).norm();
      cur[j] = cost + std::min({prev[j], cur[j - 1], prev[j - 1]});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

VlnEpisodeMetrics vlnEpisodeMetrics(const VlnEpisodeInput& in, SuccessRule rule) {
  if (in.path.empty()) throw std::logic_error("vlnEpisodeMetrics: empty path");
  if (in.distance_to_goal.size() != in.path.size())
    throw std::logic_error("vlnEpisodeMetrics: one geodesic distance per path position expected");
  VlnEpisodeMetrics m;
  for (size_t i = 1; i < in.path.size(); ++i) m.tl += (in.path[i] - in.path[i - 1]).norm();
  m.ne = in.distance_to_goal.back();
  for (double d : in.distance_to_goal) m.oracle_success = m.oracle_success || d < in.success_radius;
  m.success = rule == SuccessRule::kStopInside ? in.stop_called && m.ne < in.success_radius : m.ne <= in.success_radius;
  if (m.success) m.spl = in.start_distance / std::max({in.start_distance, m.tl, 1e-12});
  if (!in.reference.empty())
    m.ndtw = std::exp(-dtwDistance(in.path, in.reference) / (static_cast<double>(in.reference.size()) * 3.0));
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
