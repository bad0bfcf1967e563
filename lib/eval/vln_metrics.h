#pragma once
// Layer eval: metrics as pure functions of arrays and paths. Never reads files, renders or runs
// networks.
//
// VLN-CE episode metrics (reference.md section 7), from the agent's path and the geodesic
// distances the caller measured on the navmesh (this layer knows no navmesh):
//   TL    path length: sum of the Euclidean lengths of the agent's steps, metres
//   NE    geodesic distance from the final position to the goal, metres
//   OSR   some visited position was within the success radius (geodesic)
//   SR    success: `vlnce` protocol: STOP called and NE < radius; `opennav` (Open-Nav / SmartWay
//         zero-shot tables) and `robot`: the final NE <= radius, STOP or not
//   SPL   SR * d0 / max(d0, TL), d0 the start's geodesic distance to the goal
//   nDTW  exp(-DTW(path, reference) / (|reference| * 3.0)), exact DTW with Euclidean point
//         distances over the dense reference locations; `dtw: fast` uses FastDTW as VLN-CE does
//   SDTW  SR * nDTW
//   collisions  share of the 0.25 m forward sub-steps that collided (Open-Nav) and their count
// Aggregates are means over episodes; OSR, SR, SPL, nDTW, SDTW in percent as Table I prints them.
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry.h"

namespace smartway::eval {

enum class SuccessRule {
  kStopInside,   ///< vlnce: STOP called and NE < radius
  kFinalInside,  ///< opennav / robot: final NE <= radius
};

enum class DtwMethod { kExact, kFast };

struct VlnEpisodeInput {
  std::vector<core::Vec3> path;             ///< every position the agent occupied, start first
  std::vector<double> distance_to_goal;     ///< geodesic distance of each path position, metres
  std::vector<core::Vec3> reference;        ///< dense ground-truth locations (~0.25 m apart)
  double start_distance = 0;                ///< d0, geodesic, metres
  double success_radius = 3.0;              ///< metres
  bool stop_called = false;
  int forward_steps = 0, collided_steps = 0;  ///< 0.25 m sub-steps and how many collided
  DtwMethod dtw = DtwMethod::kExact;        ///< kFast for VLN-CE-identical nDTW
};

struct VlnEpisodeMetrics {
  double tl = 0, ne = 0;
  bool oracle_success = false, success = false;
  double spl = 0, ndtw = 0, sdtw = 0;
  double collision_rate = 0;  ///< collided / forward sub-steps, 0 without steps
  int collisions = 0;
};

/// Exact dynamic-time-warping distance between two paths (Euclidean point distance, 3D).
double dtwDistance(const std::vector<core::Vec3>& a, const std::vector<core::Vec3>& b);
/// FastDTW (Salvador & Chan), the approximation VLN-CE's nDTW calls (the `fastdtw` package,
/// radius 1): paths halved by averaging pairs until shorter than radius + 2, exact DTW there,
/// then DTW inside the previous path's window widened by `radius`, level by level. >= the exact
/// DTW distance; equal on short paths.
double fastDtwDistance(const std::vector<core::Vec3>& a, const std::vector<core::Vec3>& b, int radius = 1);


/// The metrics of one episode. An empty path, or distances that do not match it, is a programmer
/// error (std::logic_error): the runner builds both.
VlnEpisodeMetrics vlnEpisodeMetrics(const VlnEpisodeInput& input, SuccessRule rule);

/// Means over episodes, with the keys of eval_vln's metrics.json.
struct VlnMetrics {
  double tl = 0, ne = 0, osr = 0, sr = 0, spl = 0, ndtw = 0, sdtw = 0;  ///< percent for osr..sdtw
  double collisions = 0;       ///< mean collision rate, percent
  double collision_count = 0;  ///< mean collisions per episode
  int64_t num_episodes = 0;
};

class VlnMetricsAccumulator {
 public:
  void add(const VlnEpisodeMetrics& episode);
  VlnMetrics result() const;

 private:
  VlnMetrics sum_;
};

}  // namespace smartway::eval
